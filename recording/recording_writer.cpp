#include "recording/recording_writer.h"

#include <cstdio>
#include <system_error>

#include "codec/png_file.h"
#include "recording/map_file.h"
#include "recording/recording_csv.h"
#include "recording/recording_json.h"
#include "recording/recording_paths.h"
#include "recording/row_checks.h"

namespace vlp {

struct RecordingWriter::Impl {
  std::filesystem::path dir;
  RecordingMeta meta;
  RecordingWriterOptions options;
  FramesCsvWriter frames;
  std::optional<YawCsvWriter> yaw;
  std::optional<OdomCsvWriter> odom;
  std::optional<PoseCsvWriter> slam;
  std::optional<PoseCsvWriter> truth;
  std::size_t images_written = 0;
  bool closed = false;

  Status check_open() const {
    if (closed) return make_error(ErrorCode::kInvalidArgument, dir.string() + ": recording writer already closed");
    return Status::Ok();
  }

  // Opens a stream's file on its first row, so that absent streams leave
  // no empty files (readers take an absent odom.csv as "no odometry").
  template <typename Row>
  Status append(std::optional<CsvRowWriter<Row>>& stream, std::string_view file_name, const Row& row) {
    if (Status s = check_open(); !s) return s;
    if (!stream) {
      auto created = CsvRowWriter<Row>::create(dir / file_name);
      if (!created) return created.error();
      stream.emplace(std::move(*created));
    }
    return stream->append(row);
  }

  template <typename Stream>
  static Status finish(std::optional<Stream>& stream, bool close_it) {
    if (!stream) return Status::Ok();
    return close_it ? stream->close() : stream->flush();
  }

  Status finish_all(bool close_it) {
    Status first = close_it ? frames.close() : frames.flush();
    for (Status s : {finish(yaw, close_it), finish(odom, close_it), finish(slam, close_it), finish(truth, close_it)}) {
      if (first && !s) first = s;
    }
    return first;
  }
};

RecordingWriter::RecordingWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RecordingWriter::RecordingWriter(RecordingWriter&&) noexcept = default;
RecordingWriter& RecordingWriter::operator=(RecordingWriter&&) noexcept = default;
RecordingWriter::~RecordingWriter() = default;

Expected<RecordingWriter> RecordingWriter::create(const std::filesystem::path& dir, const RecordingMeta& meta,
                                                  const std::optional<LedMap>& map,
                                                  const RecordingWriterOptions& options) {
  if (options.png_compression_level < kMinPngCompressionLevel ||
      options.png_compression_level > kMaxPngCompressionLevel) {
    return make_error(ErrorCode::kInvalidArgument,
                      "PNG compression level " + std::to_string(options.png_compression_level) + " outside 0..9");
  }
  std::error_code ec;
  if (!options.overwrite && std::filesystem::exists(dir / kRecordingJsonName, ec)) {
    return make_error(ErrorCode::kInvalidArgument,
                      dir.string() + ": already holds a recording (set overwrite to replace it)");
  }
  std::filesystem::create_directories(dir / kImagesDirName, ec);
  if (ec) return make_error(ErrorCode::kIoError, (dir / kImagesDirName).string() + ": cannot create (" + ec.message() + ")");
  if (Status s = write_recording_json(dir / kRecordingJsonName, meta); !s) return s.error();
  if (map) {
    if (Status s = write_map_file(dir / kMapJsonName, *map); !s) return s.error();
  }
  auto frames = FramesCsvWriter::create(dir / kFramesCsvName);
  if (!frames) return frames.error();
  auto impl = std::unique_ptr<Impl>(new Impl{dir, meta, options, std::move(*frames), {}, {}, {}, {}, 0, false});
  return RecordingWriter(std::move(impl));
}

Status RecordingWriter::write_frame(TimeNs t_ns, const GrayImageView& image, int roi_x, int roi_y) {
  Impl& impl = *impl_;
  if (Status s = impl.check_open(); !s) return s;
  const CameraModel& camera = impl.meta.camera;
  if (image.empty()) return make_error(ErrorCode::kInvalidArgument, impl.dir.string() + ": write_frame: empty image");
  if (roi_x < 0 || roi_y < 0 || std::int64_t{roi_x} + image.width_px > camera.width_px ||
      std::int64_t{roi_y} + image.height_px > camera.height_px) {
    return make_error(ErrorCode::kInvalidArgument,
                      impl.dir.string() + ": write_frame: wrong image size: " + std::to_string(image.width_px) + "x" +
                          std::to_string(image.height_px) + " at roi (" + std::to_string(roi_x) + ", " +
                          std::to_string(roi_y) + ") does not fit the " + std::to_string(camera.width_px) + "x" +
                          std::to_string(camera.height_px) + " sensor");
  }
  char name[64];
  std::snprintf(name, sizeof name, "%s/%06zu.png", kImagesDirName.data(), impl.images_written);
  const FrameRow row{t_ns, name, roi_x, roi_y};
  // Check the row before writing the image, so a rejected row leaves no
  // orphan PNG behind.
  if (auto problem = check_row(row)) {
    return make_error(ErrorCode::kInvalidArgument,
                      impl.frames.path().string() + ": field " + std::string(problem->field) + ": " + problem->what);
  }
  if (impl.frames.rows() != 0) {
    if (auto problem = time_order_problem(impl.frames.last_t_ns(), t_ns, false)) {
      return make_error(ErrorCode::kOutOfOrder, impl.frames.path().string() + ": field t_ns: " + *problem);
    }
  }
  if (Status s = write_png_file(impl.dir / row.image, image, impl.options.png_compression_level); !s) return s;
  ++impl.images_written;
  return impl.frames.append(row);
}

Status RecordingWriter::append_frame(const FrameRow& row) {
  if (Status s = impl_->check_open(); !s) return s;
  return impl_->frames.append(row);
}
Status RecordingWriter::append_yaw(const YawRow& row) { return impl_->append(impl_->yaw, kYawCsvName, row); }
Status RecordingWriter::append_odom(const OdomRow& row) { return impl_->append(impl_->odom, kOdomCsvName, row); }
Status RecordingWriter::append_slam(const PoseRow& row) { return impl_->append(impl_->slam, kSlamCsvName, row); }
Status RecordingWriter::append_truth(const PoseRow& row) { return impl_->append(impl_->truth, kTruthCsvName, row); }

Status RecordingWriter::flush() {
  if (Status s = impl_->check_open(); !s) return s;
  return impl_->finish_all(false);
}

Status RecordingWriter::close() {
  if (impl_->closed) return Status::Ok();
  impl_->closed = true;
  return impl_->finish_all(true);
}

const std::filesystem::path& RecordingWriter::dir() const { return impl_->dir; }
std::size_t RecordingWriter::frames_written() const { return impl_->frames.rows(); }

}  // namespace vlp
