// The traverse manifest (io/traverse_manifest.h). The input's first byte picks what the rest is:
// even, the whole traverse.json; odd, the calibration, one element of "rigs" spliced into an
// otherwise valid manifest whose one frame uses rig "navcam".
#include "fuzz/fuzz_util.h"
#include "io/traverse_manifest.h"

namespace {

constexpr char kBeforeRig[] =
    R"({"format": "rovernav-traverse/1", "name": "fuzz",
 "site": {"name": "s", "body": "Mars", "a_m": 3396190.0, "inv_f": 169.8,
          "origin": {"lat_deg": -4.59, "lon_deg": 137.44, "height_m": -4500.0}},
 "rover": {"name": "r"},
 "rigs": [)";
constexpr char kAfterRig[] =
    R"(],
 "frames": [{"rig": "navcam", "sol": 1, "timestamp_s": 0.0, "left": "l/0.png", "right": "r/0.png"}]})";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rovernav;
  if (size < 1) return 0;
  const std::filesystem::path& dir = fuzz::ScratchDir();
  const std::filesystem::path path = dir / "traverse.json";
  const std::string rest(reinterpret_cast<const char*>(data + 1), size - 1);
  fuzz::WriteFile(path, (data[0] & 1) == 0 ? rest : kBeforeRig + rest + kAfterRig);
  fuzz::ExpectParsesOrRefuses(path.string(), [&] {
    const io::TraverseManifest manifest = io::ReadTraverseManifest(dir);
    for (const StereoRig& rig : manifest.rigs) {
      if (!rig.Validate().empty()) fuzz::Finding("rig accepted that does not validate", rig.Validate());
      for (const PinholeIntrinsics* k : {&rig.left, &rig.right}) {
        if (k->width <= 0 || k->height <= 0) fuzz::Finding("image size accepted non-positive", std::to_string(k->width));
      }
    }
    for (const io::ManifestFrame& frame : manifest.frames) {
      if (!manifest.FindRig(frame.rig)) fuzz::Finding("frame of an unknown rig", frame.rig);
      if (frame.sol < 0) fuzz::Finding("negative sol accepted", std::to_string(frame.sol));
    }
  });
  return 0;
}
