#include "admin/text_table.h"

#include <sstream>

#include <gtest/gtest.h>

namespace vlp::admin {
namespace {

TEST(Table, AlignsColumnsAndTrimsTrailingSpace) {
  Table t({{"NAME"}, {"N", Table::Align::kRight}, {"NOTE"}});
  t.add_row({"alpha", "1", ""});
  t.add_row({"b", "1234", "x"});
  std::ostringstream out;
  t.print(out);
  EXPECT_EQ(out.str(),
            "NAME      N  NOTE\n"
            "alpha     1\n"
            "b      1234  x\n");
}

TEST(Table, MissingCellsPrintEmpty) {
  Table t({{"A"}, {"B"}});
  t.add_row({"only"});
  std::ostringstream out;
  t.print(out);
  EXPECT_EQ(out.str(), "A     B\nonly\n");
}

TEST(Format, UtcAndDurations) {
  EXPECT_EQ(format_utc(0), "-");
  EXPECT_EQ(format_utc(1'700'000'000'123'456'789), "2023-11-14T22:13:20Z");
  EXPECT_EQ(format_duration(3'723'000'000'000), "01:02:03");
  EXPECT_EQ(format_duration(90'061'000'000'000), "1d 01:01:01");
  EXPECT_EQ(format_fixed(1.23456, 2), "1.23");
}

}  // namespace
}  // namespace vlp::admin
