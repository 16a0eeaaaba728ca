# The paper's figures: one driver with a subcommand per figure (see paper.cpp).
grainline_example(paper paper.cpp)
