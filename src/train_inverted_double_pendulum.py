"""Sec. V-A / V-C: train one run on InvertedDoublePendulumBulletEnv-v0 (problem 'inverted_double_pendulum'). See --help for every flag."""
import sys

from experiment import main

if __name__ == "__main__":
    sys.exit(main("inverted_double_pendulum"))
