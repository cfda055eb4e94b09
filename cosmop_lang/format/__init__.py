"""The formatter of `.cltl` files (`cosmopc fmt`): one canonical layout from the AST, comments kept.

`comments` finds the comments the parser skips, `layout` prints a module, `verify` compares two
modules' ASTs with spans aside, and `files` formats files on disk (check, diff, atomic writes).
"""
