"""The language server (`cosmopc lsp`): `analysis` diagnoses a document with the library's front
end, `index` resolves its names, `features` answers hover and completion, `positions` converts
offsets, and `server` speaks the protocol (pygls, imported only by `cosmopc lsp`).
"""
