"""Lesson 00: an infinite loop at import time."""
while True:
    pass
