"""Sec. V-A / V-C: train one run on LunarLanderContinuous-v3 (problem 'lunar_lander'). See --help for every flag."""
import sys

from experiment import main

if __name__ == "__main__":
    sys.exit(main("lunar_lander"))
