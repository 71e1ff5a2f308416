"""The paper's section-5 study on the reference rotary axis (see testbed.scenarios.rotary_paper).

Usage: python scenarios/rotary_paper.py [--out DIR] [--duration S] [--settle S] [--seed N] [--no-plots]
(same as: testbed run rotary-paper)
"""

from testbed.scenarios import rotary_paper

if __name__ == "__main__":
    rotary_paper.main()
