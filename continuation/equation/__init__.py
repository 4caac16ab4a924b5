"""What the engine is given: characteristic equations (compiled callables, quasi-polynomials,
expressions typed on the command line), delay systems, and quantities with units."""
