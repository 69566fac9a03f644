"""Sec. V-A / V-C: train one run on InvertedPendulumBulletEnv-v0 (problem 'inverted_pendulum'). See --help for every flag."""
import sys

from experiment import main

if __name__ == "__main__":
    sys.exit(main("inverted_pendulum"))
