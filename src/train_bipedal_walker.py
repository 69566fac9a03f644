"""Sec. V-A / V-C: train one run on BipedalWalker-v3 (problem 'bipedal_walker'). See --help for every flag."""
import sys

from experiment import main

if __name__ == "__main__":
    sys.exit(main("bipedal_walker"))
