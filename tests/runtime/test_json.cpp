// ffvo::Json: parse / serialize round trips, exact numbers, escapes, and parse errors that
// name the line and column.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "ffvo/runtime/error.h"
#include "ffvo/runtime/json.h"

using namespace ffvo;

namespace {
std::string parse_error(const std::string& text) {
  try {
    Json::parse(text, "cfg.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST(Json, ParsesEveryType) {
  Json j = Json::parse(R"({"a": 1, "b": -2.5e3, "c": "x\ty", "d": [true, false, null],
                          "e": {}, "f": [], "g": 0.1})");
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.size(), 7u);
  EXPECT_TRUE(j.at("a").is_integer());
  EXPECT_EQ(j.get_int("a"), 1);
  EXPECT_FALSE(j.at("b").is_integer());
  EXPECT_EQ(j.get_number("b"), -2500.0);
  EXPECT_EQ(j.get_int("b"), -2500);  // exact integer value
  EXPECT_EQ(j.get_string("c"), "x\ty");
  EXPECT_TRUE(j.at("d")[0].as_bool());
  EXPECT_FALSE(j.at("d")[1].as_bool());
  EXPECT_TRUE(j.at("d")[2].is_null());
  EXPECT_TRUE(j.at("e").is_object());
  EXPECT_TRUE(j.at("f").is_array());
  EXPECT_EQ(j.get_number("g"), 0.1);
  // Insertion order is kept.
  EXPECT_EQ(j.as_object()[0].first, "a");
  EXPECT_EQ(j.as_object()[6].first, "g");
}

TEST(Json, RoundTripCompactAndPretty) {
  Json j = Json::object();
  j["name"] = "pi3 \"large\"\n\\";
  j["depth"] = 36;
  j["eps"] = 1e-6;
  j["third"] = 1.0 / 3.0;
  j["big"] = int64_t(9007199254740993LL);  // 2^53 + 1: exact as an integer
  j["min"] = int64_t(INT64_MIN);
  j["neg_zero"] = -0.0;
  j["tiny"] = 5e-324;
  j["ctl"] = std::string("a\x01" "b", 3);
  j["utf8"] = "\xc3\xa9\xe2\x82\xac";
  Json arr = Json::array();
  arr.push_back(1);
  arr.push_back(Json::object());
  arr.push_back(Json());
  j["list"] = arr;
  for (int indent : {-1, 0, 2}) {
    std::string s = j.dump(indent);
    Json back = Json::parse(s);
    EXPECT_EQ(back, j) << s;
    EXPECT_EQ(back.dump(indent), s);
  }
  EXPECT_EQ(Json::parse(j.dump()).get_int("big"), 9007199254740993LL);
  EXPECT_EQ(Json::parse(j.dump()).get_number("third"), 1.0 / 3.0);
  EXPECT_TRUE(std::signbit(Json::parse(j.dump()).get_number("neg_zero")));
  EXPECT_EQ(Json::parse("{\"k\":1}").dump(), "{\"k\":1}");
  EXPECT_EQ(Json(2.0).dump(), "2.0");  // stays a real, not an integer
  EXPECT_EQ(Json::parse("[1,2]").dump(2), "[1, 2]");  // short scalar arrays stay on one line
  EXPECT_EQ(Json::parse("{\"a\":[1,{}]}").dump(2), "{\n  \"a\": [\n    1,\n    {}\n  ]\n}");
  EXPECT_EQ(json_quote("a\"b\x1f"), "\"a\\\"b\\u001f\"");
}

TEST(Json, UnicodeEscapes) {
  EXPECT_EQ(Json::parse(R"("\u00e9\u20ac\ud83d\ude00\/")").as_string(),
            "\xc3\xa9\xe2\x82\xac\xf0\x9f\x98\x80/");
  EXPECT_NE(parse_error(R"("\ud83d")").find("unpaired surrogate"), std::string::npos);
  EXPECT_NE(parse_error(R"("\ude00")").find("unpaired surrogate"), std::string::npos);
  EXPECT_NE(parse_error(R"("\u12g4")").find("invalid hex digit"), std::string::npos);
}

TEST(Json, LargeIntegersBecomeDoubles) {
  Json j = Json::parse("123456789012345678901234567890");
  EXPECT_FALSE(j.is_integer());
  EXPECT_NEAR(j.as_number(), 1.2345678901234568e29, 1e14);
  EXPECT_THROW(j.as_int(), Error);
}

TEST(Json, ErrorsNamePosition) {
  EXPECT_EQ(parse_error("{\"a\": 1,\n  \"b\": }"),
            "cfg.json: line 2, column 8: unexpected '}', expected a value");
  EXPECT_EQ(parse_error(""), "cfg.json: line 1, column 1: unexpected end of input, expected a value");
  EXPECT_EQ(parse_error("[1, 2"), "cfg.json: line 1, column 6: unexpected end of input inside an array");
  EXPECT_EQ(parse_error("{\"a\":1} x"),
            "cfg.json: line 1, column 9: unexpected 'x' after the end of the JSON value");
  EXPECT_EQ(parse_error("{\"a\":1,\"a\":2}"), "cfg.json: line 1, column 8: duplicate key 'a'");
  EXPECT_EQ(parse_error("\n\n  \"abc"), "cfg.json: line 3, column 3: unterminated string");
  EXPECT_EQ(parse_error("[01]"), "cfg.json: line 1, column 3: invalid number: leading zero");
  EXPECT_EQ(parse_error("[1.]"),
            "cfg.json: line 1, column 4: invalid number: expected a digit after '.'");
  EXPECT_EQ(parse_error("[tru]"), "cfg.json: line 1, column 2: invalid literal, expected 'true'");
  EXPECT_EQ(parse_error("{1:2}"), "cfg.json: line 1, column 2: expected a string key, got '1'");
  EXPECT_EQ(parse_error("{\"a\" 2}"), "cfg.json: line 1, column 6: expected ':' after key 'a'");
  EXPECT_EQ(parse_error("[\"a\nb\"]"),
            "cfg.json: line 1, column 4: control character \\x0a inside a string (must be escaped)");
  EXPECT_EQ(parse_error("[1e999]"), "cfg.json: line 1, column 2: number out of range");
  EXPECT_EQ(parse_error("\"\\q\""), "cfg.json: line 1, column 3: invalid escape '\\q'");
  EXPECT_EQ(parse_error("NaN"), "cfg.json: line 1, column 1: unexpected 'N', expected a value");
}

TEST(Json, DeepNestingIsAnErrorNotACrash) {
  std::string deep(100000, '[');
  EXPECT_NE(parse_error(deep).find("nesting deeper than 200 levels"), std::string::npos);
  std::string ok(150, '[');
  ok += std::string(150, ']');
  EXPECT_NO_THROW(Json::parse(ok));
}

TEST(Json, TypeErrorsNameTheKey) {
  Json j = Json::parse(R"({"depth": "36", "dim": 1.5})");
  std::string e;
  try { j.get_int("depth"); } catch (const Error& x) { e = x.what(); }
  EXPECT_EQ(e, "key 'depth': expected integer, got string");
  try { j.get_int("dim"); } catch (const Error& x) { e = x.what(); }
  EXPECT_EQ(e, "key 'dim': expected integer, got 1.5");
  try { j.at("heads"); } catch (const Error& x) { e = x.what(); }
  EXPECT_EQ(e, "missing key 'heads'");
  try { j.at("depth")[0]; } catch (const Error& x) { e = x.what(); }
  EXPECT_EQ(e, "expected array, got string");
  EXPECT_THROW(Json::parse("[1]")[1], Error);
}

TEST(Json, NonFiniteNumbersAreRefusedOnWrite) {
  EXPECT_THROW(Json(std::nan("")).dump(), Error);
  EXPECT_THROW(Json(INFINITY).dump(), Error);
}
