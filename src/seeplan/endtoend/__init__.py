"""End to end: a camera frame in, a feasible plan and pictures of it out."""
