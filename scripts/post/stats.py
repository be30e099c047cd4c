"""Small statistics for the studies' reports: means over seeds, spreads, Student's t.

Kept here, not taken from SciPy, because Debian's python3-scipy is not among the project's
dependencies and these few lines are all the reports need.
"""
import math
import statistics

# two-sided 5 % critical values of Student's t, by degrees of freedom
T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262, 10: 2.228,
       11: 2.201, 12: 2.179, 13: 2.160, 14: 2.145, 15: 2.131, 20: 2.086, 25: 2.060, 30: 2.042}


def t_critical(df):
    """The two-sided 5 % critical t for df degrees of freedom (the next tabulated df up, and
    30's value beyond it: conservative)."""
    return T95.get(df) or T95[min((k for k in T95 if k >= df), default=30)]


def mean_std(values):
    """Mean and sample standard deviation (NaN where undefined)."""
    values = list(values)
    if not values:
        return math.nan, math.nan
    return statistics.mean(values), statistics.stdev(values) if len(values) > 1 else math.nan


def confidence_interval(values):
    """The 95 % confidence interval of the mean (Student's t over n - 1 degrees of freedom)."""
    m, s = mean_std(values)
    if len(values) < 2:
        return m, m
    half = t_critical(len(values) - 1) * s / math.sqrt(len(values))
    return m - half, m + half
