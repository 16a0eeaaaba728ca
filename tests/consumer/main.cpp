// A user's program, built against the installed package only.
#include <grainline/grainline.hpp>

#include <cstdio>

int main() {
  grainline::analysis::ContactNetwork<2> net;
  net.validate();
  std::printf("consumer: grainline headers found and usable\n");
  return 0;
}
