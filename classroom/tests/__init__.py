"""The classroom tools' tests, loaded by tests.py."""
