"""Pure numerics for fg_nodes. Imports numpy and pinocchio only, never middleware."""
