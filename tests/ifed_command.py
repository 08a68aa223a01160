"""The command line of one ifed run and the failure exit for the Python tests (tests/*/*.py)."""
import sys


def ifed_command(ifed, ranks, prm):
    """ifed on prm, under mpirun (as root, oversubscribed) for more than one rank."""
    cmd = [ifed, prm]
    if ranks > 1:
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(ranks)] + cmd
    return cmd


def fail(message):
    """Print the FAIL line the test harness looks for and exit with status 1."""
    print("FAIL: " + message)
    sys.exit(1)
