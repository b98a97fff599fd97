# The examples are separate projects that use an installed mobimo; tests/cli installs this
# build into a temporary prefix and builds each of them with find_package(mobimo).
