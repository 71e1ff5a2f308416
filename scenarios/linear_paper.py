"""The paper's section-5 study on the reference linear axis (see testbed.scenarios.linear_paper).

Usage: python scenarios/linear_paper.py [--out DIR] [--duration S] [--settle S] [--seed N] [--no-plots]
(same as: testbed run linear-paper)
"""

from testbed.scenarios import linear_paper

if __name__ == "__main__":
    linear_paper.main()
