# The example projects are built against an installed mobimo by tests/cli (find_package).
