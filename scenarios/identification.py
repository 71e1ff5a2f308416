"""Friction identification on a reference axis, paper figures 1-4 (see testbed.scenarios.identification).

Usage: python scenarios/identification.py [--out DIR] [--duration S] [--samples N]
       [--outliers FRAC] [--delta N] [--axis linear|rotary] [--no-plots]
(same as: testbed run identification)
"""

from testbed.scenarios import identification

if __name__ == "__main__":
    identification.main()
