"""Task classes and factories of the cx4 domain, installed as `cx4_suite.tasks`."""
