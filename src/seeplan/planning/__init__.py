"""Planning: the domain's causal laws in ASP, solved by clingo shortest plans first."""
