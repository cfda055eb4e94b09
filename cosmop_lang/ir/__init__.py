"""The IR, the bottom layer the passes share: `nodes` (immutable nodes with a type and a span
per occurrence, s-expressions, hash-consing), `types` (`Type`: bool, int, real, enums),
`program` (the declarations of a file) and `constraints` (`Constraint`, `Program`)."""
