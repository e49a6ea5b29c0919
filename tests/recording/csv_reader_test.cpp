#include "recording/csv.h"

#include <gtest/gtest.h>

namespace vlp {
namespace {

TEST(ParseNumbers, AcceptsWholeNumbersOnly) {
  EXPECT_EQ(parse_int64("123"), 123);
  EXPECT_EQ(parse_int64("-5"), -5);
  EXPECT_EQ(parse_int64("+7"), 7);
  EXPECT_EQ(parse_int64("9223372036854775807"), INT64_MAX);
  EXPECT_FALSE(parse_int64("9223372036854775808"));
  EXPECT_FALSE(parse_int64(""));
  EXPECT_FALSE(parse_int64("12a"));
  EXPECT_FALSE(parse_int64("1.0"));
  EXPECT_FALSE(parse_int64("1e9"));
  EXPECT_FALSE(parse_int64("+-1"));
  EXPECT_FALSE(parse_int64("0x10"));

  EXPECT_EQ(parse_finite_double("0.0123"), 0.0123);
  EXPECT_EQ(parse_finite_double("-2.5e-3"), -2.5e-3);
  EXPECT_EQ(parse_finite_double("+1.5"), 1.5);
  EXPECT_EQ(parse_finite_double("3"), 3.0);
  EXPECT_FALSE(parse_finite_double("nan"));
  EXPECT_FALSE(parse_finite_double("NaN"));
  EXPECT_FALSE(parse_finite_double("inf"));
  EXPECT_FALSE(parse_finite_double("-infinity"));
  EXPECT_FALSE(parse_finite_double("1e400"));
  EXPECT_FALSE(parse_finite_double("1,5"));
  EXPECT_FALSE(parse_finite_double("1.5 m"));
  EXPECT_FALSE(parse_finite_double(""));
}

TEST(CsvReader, FindsColumnsByNameInAnyOrderIgnoringExtras) {
  auto reader = CsvReader::open("extra,b,a\nx,2,1\ny,4,3\n", "t.csv", {"a", "b"});
  ASSERT_TRUE(reader) << reader.error().message;
  ASSERT_TRUE(*reader->next());
  EXPECT_EQ(reader->field(0), "1");
  EXPECT_EQ(reader->field(1), "2");
  EXPECT_EQ(reader->line(), 2u);
  ASSERT_TRUE(*reader->next());
  EXPECT_EQ(reader->field(0), "3");
  auto end = reader->next();
  ASSERT_TRUE(end);
  EXPECT_FALSE(*end);
}

TEST(CsvReader, HandlesBomCrlfBlankLinesQuotesAndSpaces) {
  auto reader = CsvReader::open("\xEF\xBB\xBFname, v\r\n\r\n\"a,\"\"b\"\" \", 5 \r\n\nlast,\n", "t.csv", {"name", "v"});
  ASSERT_TRUE(reader) << reader.error().message;
  ASSERT_TRUE(*reader->next());
  EXPECT_EQ(reader->field(0), "a,\"b\" ");
  EXPECT_EQ(reader->field(1), "5");
  EXPECT_EQ(reader->line(), 3u);
  ASSERT_TRUE(*reader->next());
  EXPECT_EQ(reader->field(0), "last");
  EXPECT_EQ(reader->field(1), "");
  EXPECT_EQ(reader->line(), 5u);
  EXPECT_FALSE(*reader->next());
}

TEST(CsvReader, MissingColumnNamesTheFileAndColumn) {
  auto reader = CsvReader::open("t_ns,image\n1,a.png\n", "rec/frames.csv", {"t_ns", "roi_x"});
  ASSERT_FALSE(reader);
  EXPECT_EQ(reader.error().message, "rec/frames.csv line 1: missing column 'roi_x' (header is 't_ns,image')");
}

TEST(CsvReader, RejectsEmptyFileAndDuplicateHeader) {
  auto empty = CsvReader::open("\n\n", "e.csv", {"a"});
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message.find("e.csv: empty file"), std::string::npos);
  auto dup = CsvReader::open("a,b,a\n", "d.csv", {"b"});
  ASSERT_FALSE(dup);
  EXPECT_NE(dup.error().message.find("'a' appears twice"), std::string::npos);
}

TEST(CsvReader, FieldCountMustMatchTheHeader) {
  auto reader = CsvReader::open("a,b\n1,2\n1,2,3\n", "f.csv", {"a"});
  ASSERT_TRUE(reader);
  ASSERT_TRUE(*reader->next());
  auto bad = reader->next();
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message, "f.csv line 3: 3 fields, the header has 2");
}

TEST(CsvReader, RejectsBadQuoting) {
  for (const char* text : {"a\n\"open\n", "a\n\"x\"y\n", "a\nx\"y\n"}) {
    auto reader = CsvReader::open(text, "q.csv", {"a"});
    ASSERT_TRUE(reader);
    auto row = reader->next();
    ASSERT_FALSE(row) << text;
    EXPECT_NE(row.error().message.find("q.csv line 2"), std::string::npos);
  }
}

TEST(CsvReader, RejectsOverlongLines) {
  std::string text = "a\n" + std::string(kMaxCsvLineBytes + 1, '1') + "\n";
  auto reader = CsvReader::open(text, "l.csv", {"a"});
  ASSERT_TRUE(reader);
  auto row = reader->next();
  ASSERT_FALSE(row);
  EXPECT_EQ(row.error().code, ErrorCode::kLimitExceeded);
}

TEST(CsvReader, TypedFieldErrorsNameFileLineFieldAndValue) {
  auto reader = CsvReader::open("t_ns,yaw_rad\n1,0.5\nabc,nan\n", "frames.csv", {"t_ns", "yaw_rad"});
  ASSERT_TRUE(reader);
  ASSERT_TRUE(*reader->next());
  EXPECT_EQ(*reader->int64_field(0), 1);
  EXPECT_EQ(*reader->finite_double_field(1), 0.5);
  ASSERT_TRUE(*reader->next());
  EXPECT_EQ(reader->int64_field(0).error().message, "frames.csv line 3, field t_ns: 'abc' is not an integer");
  EXPECT_EQ(reader->finite_double_field(1).error().message,
            "frames.csv line 3, field yaw_rad: 'nan' is not a finite number");
}

}  // namespace
}  // namespace vlp
