// Translation unit that carries the test suites' shared precompiled header.
