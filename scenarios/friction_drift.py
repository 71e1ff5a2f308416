"""The friction-drift study (see testbed.scenarios.friction_drift).

Usage: python scenarios/friction_drift.py [--out DIR] [--duration S] [--seed N] [--no-plots] [options]
(same as: testbed run friction-drift; --help lists the options)
"""

from testbed.scenarios import friction_drift

if __name__ == "__main__":
    friction_drift.main()
