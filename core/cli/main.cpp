#include "core/registry.hpp"
#include <cstdio>
int main() {
  for (auto& n : terminus::BlockRegistry::instance().names()) std::puts(terminus::BlockRegistry::instance().doc(n).format().c_str());
}
