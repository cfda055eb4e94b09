"""cosmop-lang: a compiler for CLTLB(D) task specifications for mobile robots."""
