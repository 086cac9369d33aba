"""Reference data of the tests, each value with its source."""
