"""The engine's tests, loaded by tests.py; support.py holds what every test module shares."""
