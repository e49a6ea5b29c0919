#include "tools/loadgen/prepared_scene.h"

#include "codec/png_codec.h"
#include "codec/zstd_gray8.h"
#include "core/roi_extractor.h"
#include "sim/scenario.h"
#include "sim/simulation.h"

namespace vlp::loadgen {

Expected<PreparedScene> prepare_scene(int stops, std::uint64_t seed, v1::ImageEncoding encoding) {
  if (encoding != v1::IMAGE_ENCODING_PNG && encoding != v1::IMAGE_ENCODING_GRAY8_SUB_ZSTD) {
    return make_error(ErrorCode::kInvalidArgument, "crops are encoded as PNG or GRAY8_SUB_ZSTD");
  }
  sim::ScenarioOptions options;
  options.seed = seed;
  // Five frames per stop in the grid scenario; one frame per stop is enough.
  constexpr int kGridFramesPerStop = 5;
  options.size = stops * kGridFramesPerStop;
  Expected<sim::ScenarioSpec> spec = sim::make_grid_scenario(options);
  if (!spec) return spec.error();
  sim::SimulationOptions sim_options;
  sim_options.seed = seed;
  Expected<sim::Simulation> simulation = sim::Simulation::create(*spec, sim_options);
  if (!simulation) return simulation.error();

  PreparedScene scene;
  scene.camera = spec->camera;
  scene.mount = spec->mount;
  scene.map = spec->map;
  sim::RenderScratch scratch;
  sim::RenderedFrame frame;
  std::size_t total_bytes = 0;
  for (std::size_t k = 0; k < simulation->frame_count(); k += kGridFramesPerStop) {
    simulation->render_frame(k, scratch, frame);
    const double t_s = static_cast<double>(simulation->frame_times_ns()[k] - spec->start_ns) * 1e-9;
    PreparedStop stop;
    stop.truth = spec->trajectory.pose_at(t_s);
    RoiExtractor extractor;  // what the SDK runs on board
    for (const Roi& box : extractor.extract(frame.image.view())) {
      const GrayImageView view = frame.image.view().crop(box.x_px, box.y_px, box.width_px, box.height_px);
      Expected<std::vector<std::uint8_t>> bytes =
          encoding == v1::IMAGE_ENCODING_PNG ? encode_png_gray8(view) : encode_zstd_gray8(view);
      if (!bytes) return bytes.error();
      v1::Crop crop;
      crop.set_roi_x(box.x_px);
      crop.set_roi_y(box.y_px);
      crop.set_width_px(static_cast<std::uint32_t>(box.width_px));
      crop.set_height_px(static_cast<std::uint32_t>(box.height_px));
      crop.set_encoding(encoding);
      crop.set_data(bytes->data(), bytes->size());
      total_bytes += bytes->size();
      stop.crops.push_back(std::move(crop));
    }
    if (!stop.crops.empty()) scene.stops.push_back(std::move(stop));
  }
  if (scene.stops.empty()) return make_error(ErrorCode::kInternal, "no stop of the grid scenario shows an LED");
  scene.crop_bytes = total_bytes / scene.stops.size();
  return scene;
}

}  // namespace vlp::loadgen
