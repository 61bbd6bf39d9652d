# One libFuzzer target per reader (built with clang and KEYRIG_BUILD_FUZZ=ON). With any other
# compiler the same sources are built against a small driver that replays the seed corpus, so
# the targets keep compiling and the corpus runs as a regression test.
