"""Both reference plants under an open-loop sinusoidal current (see testbed.scenarios.open_loop).

Usage: python scenarios/open_loop.py [--out DIR] [--duration S] [--no-plots]
(same as: testbed run open-loop)
"""

from testbed.scenarios import open_loop

if __name__ == "__main__":
    open_loop.main()
