"""One-parameter branches: roots followed along a parameter, Hopf points and real-root mergers."""
