"""The report's environment block: versions read from the installed distributions are the
ones the imported packages state."""
import reports.build as build


def test_versions_are_those_of_the_imported_packages():
    import matplotlib
    import mpmath
    import numpy
    import scipy
    import sympy
    env = build.environment()
    for name, module in (("numpy", numpy), ("scipy", scipy), ("sympy", sympy), ("mpmath", mpmath),
                         ("matplotlib", matplotlib)):
        assert env[name] == module.__version__
    try:
        import flint
    except ImportError:
        assert env["python-flint"] is None
    else:
        assert env["python-flint"] == flint.__version__
