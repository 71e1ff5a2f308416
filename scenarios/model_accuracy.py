"""The model-accuracy study (see testbed.scenarios.model_accuracy).

Usage: python scenarios/model_accuracy.py [--out DIR] [--duration S] [--seed N] [--no-plots] [options]
(same as: testbed run model-accuracy; --help lists the options)
"""

from testbed.scenarios import model_accuracy

if __name__ == "__main__":
    model_accuracy.main()
