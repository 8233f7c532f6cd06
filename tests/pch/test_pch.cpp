// Translation unit that carries the test suites' shared precompiled header (no tests of its
// own; it is not registered with CTest).
