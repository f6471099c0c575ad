"""Perception: bottom-up (io → segment → localize → associate) and top-down
recognition on demand."""
