"""Sec. V-A / V-C: train one run on MountainCarContinuous-v0 (problem 'mountain_car'). See --help for every flag."""
import sys

from experiment import main

if __name__ == "__main__":
    sys.exit(main("mountain_car"))
