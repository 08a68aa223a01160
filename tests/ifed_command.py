"""The command line of one ifed run for the Python tests (tests/*/*.py)."""


def ifed_command(ifed, ranks, prm):
    """ifed on prm, under mpirun (as root, oversubscribed) for more than one rank."""
    cmd = [ifed, prm]
    if ranks > 1:
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(ranks)] + cmd
    return cmd
