"""Static checks: the symbol table, names and type rules."""
