"""Drawing for the stand-in figures of the report-build tests (a module of its own, so that
worker processes can pickle it by name)."""


def line_plot(data):
    """One small line plot of ``data["x"]``."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(2, 2))
    ax.plot(data["x"])
    return fig
