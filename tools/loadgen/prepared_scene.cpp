#include "tools/loadgen/prepared_scene.h"

#include "codec/png_codec.h"
#include "core/roi_extractor.h"
#include "sim/scenario.h"
#include "sim/simulation.h"

namespace vlp::loadgen {

Expected<PreparedScene> prepare_scene(int stops, std::uint64_t seed) {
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
      Expected<std::vector<std::uint8_t>> png =
          encode_png_gray8(frame.image.view().crop(box.x_px, box.y_px, box.width_px, box.height_px));
      if (!png) return png.error();
      v1::Crop crop;
      crop.set_roi_x(box.x_px);
      crop.set_roi_y(box.y_px);
      crop.set_width_px(static_cast<std::uint32_t>(box.width_px));
      crop.set_height_px(static_cast<std::uint32_t>(box.height_px));
      crop.set_encoding(v1::IMAGE_ENCODING_PNG);
      crop.set_data(png->data(), png->size());
      total_bytes += png->size();
      stop.crops.push_back(std::move(crop));
    }
    if (!stop.crops.empty()) scene.stops.push_back(std::move(stop));
  }
  if (scene.stops.empty()) return make_error(ErrorCode::kInternal, "no stop of the grid scenario shows an LED");
  scene.crop_bytes = total_bytes / scene.stops.size();
  return scene;
}

}  // namespace vlp::loadgen
