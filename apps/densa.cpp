// densa: the command-line front end. Parses arguments into option structs and calls the modules;
// errors the user can act on are printed as one line and give exit code 2. The commands that
// fit (commands.hpp kFitCommands) are handed to densa-fit, next to this program.
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <malloc.h>
#include <cstdlib>
#include <cstdint>
#include <sys/mman.h>
#include <string>
#include <unistd.h>
#include <vector>

#include "apps/commands.hpp"
#include "dem/io/provenance.hpp"

namespace {

// execv densa-fit with these arguments; returns only when it cannot.
int hand_over(int argc, char** argv) {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::string fit = (ec ? std::filesystem::path(argv[0]) : self).parent_path() / "densa-fit";
  std::vector<char*> args(argv, argv + argc);
  args.push_back(nullptr);
  execv(fit.c_str(), args.data());
  std::fprintf(stderr, "densa: error: `densa %s` runs in %s, which cannot be started (%s): build or "
               "install densa-fit next to densa\n",
               argv[1], fit.c_str(), std::strerror(errno));
  return 4;
}

// The heap in 2 MB pages where the kernel offers them (transparent huge pages in "madvise"
// mode, Debian's default): the first touch of a 2 MB page is one fault where 512 small pages
// are 512 (4 MB: 0.3 ms against 10 ms on this VM). The heap's top is moved to a 2 MB boundary
// by a block that is kept and never touched (no memory, only addresses), and the 8 MB beyond it
// are marked. Without huge pages nothing changes.
void heap_in_huge_pages() {
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  mallopt(M_TOP_PAD, 8 << 20);  // each extension of the heap 8 MB beyond what was asked
  void* probe = std::malloc(kHuge);  // where the top starts (the heap grows by it and the pad)
  if (!probe) return;
  const auto start = reinterpret_cast<std::uintptr_t>(probe);
  // Past the probe's end, where malloc wrote the next chunk's header: a 2 MB range with one
  // small page touched already stays in small pages.
  const auto lo = (start + kHuge + 64 + kHuge - 1) & ~(kHuge - 1);
  std::free(probe);
  // [start, lo): kept for the process's life, so that the next blocks start at lo (volatile:
  // a block that is never read is otherwise not allocated at all).
  [[maybe_unused]] static void* volatile filler = nullptr;
  filler = std::malloc(lo - start - 32);
  const auto hi = reinterpret_cast<std::uintptr_t>(sbrk(0)) & ~(kHuge - 1);
  if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1)
    for (const auto& c : densa::apps::kFitCommands)
      if (std::strcmp(argv[1], c.name) == 0) return hand_over(argc, argv);
  // The heap, for the commands densa runs itself (not for those it hands over). Blocks up to
  // 4 MB come from the heap and stay there when freed (up to 8 MB of free top), for the next
  // allocation to reuse: glibc would map each block above 128 kB on its own and
  // unmap it when freed, and a fresh page costs a fault (10 us a 4 kB page on this VM). For
  // `densa voronoi` of 4000 spheres that was 120 of its 600 faults (the file's text freed, the
  // output's allocated). Larger blocks (the lists of millions of particles) are mapped as
  // before, so a large run's peak memory does not move.
  mallopt(M_MMAP_THRESHOLD, 4 << 20);
  mallopt(M_TRIM_THRESHOLD, 8 << 20);
  heap_in_huge_pages();
  const auto app = densa::apps::make_app();
  const densa::apps::Context ctx{densa::io::command_line(argc, argv)};
  // The fitting commands are listed in --help, in the order of before; never parsed here.
  auto listed = [&](const char* name) { app->add_subcommand(name, densa::apps::fit_command_summary(name)); };
  densa::apps::register_unitcell(*app, ctx);
  listed("fit");
  densa::apps::register_fe_reference(*app, ctx);
  densa::apps::register_dem(*app, ctx);
  listed("validate");
  listed("calibrate");
  return densa::apps::run_app(*app, argc, argv);
}
