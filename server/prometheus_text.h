#pragma once
// Pieces of the Prometheus text exposition format (version 0.0.4) shared by
// everything /metrics renders (metrics.h, process_metrics.h, build_info.h,
// the per-building counts), so that each family is written the same way.
//
// Thread safety: pure functions.

#include <cstdint>
#include <string>
#include <string_view>

namespace vlp::server {

// "# HELP name help\n# TYPE name type\n".
void prometheus_header(std::string& out, std::string_view name, std::string_view type, std::string_view help);
// "name value\n" or "name{labels} value\n" (labels already rendered).
void prometheus_sample(std::string& out, std::string_view name, std::string_view labels, std::uint64_t value);
void prometheus_sample(std::string& out, std::string_view name, std::string_view labels, double value);
// A label value with \\, \" and \n escaped.
std::string prometheus_escape(std::string_view value);
// `name="value"` with the value escaped.
std::string prometheus_label(std::string_view name, std::string_view value);
// The shortest text that reads back as the same double (a start time in
// seconds since 1970 needs more than "%.9g"'s nine digits); NaN, +Inf, -Inf.
std::string prometheus_double(double value);

}  // namespace vlp::server
