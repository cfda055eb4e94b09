// The cosmop-lang extension: starts `cosmopc lsp` and hands it the .cltl files.
"use strict";

const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function settings() {
  const config = vscode.workspace.getConfiguration("cosmop");
  const out = { const: config.get("const") || {} };
  const scene = config.get("scene");
  if (scene) {
    out.scene = scene;
  }
  return out;
}

function activate(context) {
  const config = vscode.workspace.getConfiguration("cosmop");
  const serverOptions = {
    command: config.get("server.command") || "cosmopc",
    args: config.get("server.args") || ["lsp"],
  };
  const clientOptions = {
    documentSelector: [{ scheme: "file", language: "cltl" }],
    initializationOptions: settings(),
    synchronize: { configurationSection: "cosmop" },
  };
  client = new LanguageClient("cosmop", "cosmop-lang", serverOptions, clientOptions);
  context.subscriptions.push(
    vscode.commands.registerCommand("cosmop.solveActiveFile", async () => {
      const editor = vscode.window.activeTextEditor;
      if (!editor || editor.document.languageId !== "cltl") {
        vscode.window.showWarningMessage("Open a .cltl file to solve it.");
        return;
      }
      // the server's command (registered by the client): status, bound and a trace file
      await vscode.commands.executeCommand("cosmop.solve", editor.document.uri.toString());
    })
  );
  client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
