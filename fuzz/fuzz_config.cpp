// The episode config YAML (--config, --set, protocol sections): parse, validate, and the property
// that what is printed loads back to the same config.
#include <cstdio>
#include <cstdlib>

#include "fuzz_util.h"
#include "occamview/core/error.h"
#include "occamview/episode/episode_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace occamview;
  EpisodeConfig c;
  try {
    c = parseEpisodeConfig(fuzz::text(data, size), "fuzz.yaml");
  } catch (const Error&) {
    return 0;
  }
  const EpisodeConfig back = parseEpisodeConfig(episodeConfigYaml(c), "printed");
  if (episodeConfigJson(back) != episodeConfigJson(c)) {  // print → load lost or changed a setting
    std::fprintf(stderr, "parsed:\n%s\nprinted and loaded back:\n%s\n", episodeConfigJson(c).c_str(),
                 episodeConfigJson(back).c_str());
    std::abort();
  }
  try {
    c.validate();
  } catch (const Error&) {
  }
  return 0;
}
