#include <gtest/gtest.h>

#include <cmath>

#include "lib/common/json.hpp"

namespace parapick::common {
namespace {

TEST(Json, WritesObjectsInInsertionOrder) {
  Json o = Json::object();
  o.set("b", 1).set("a", "x").set("c", Json::array({1.5, 2}));
  EXPECT_EQ(o.dump(), R"({"b":1,"a":"x","c":[1.5,2]})");
}

TEST(Json, EscapesAndNulls) {
  Json o = Json::object();
  o.set("s", "quote \" back \\ nl \n tab \t bell \x07");
  o.set("nan", std::nan(""));
  o.set("n", nullptr);
  EXPECT_EQ(o.dump(), R"({"s":"quote \" back \\ nl \n tab \t bell \u0007","nan":null,"n":null})");
}

TEST(Json, NumbersRoundTrip) {
  Json a = Json::array();
  a.push(0.1).push(-252.59834567812345).push(1e-9).push(3);
  EXPECT_EQ(a.dump(), "[0.1,-252.59834567812345,1e-09,3]");
}

TEST(Json, PrettyPrintKeepsNumberArraysOnOneLine) {
  Json o = Json::object();
  Json rows = Json::array();
  rows.push(Json::array({1, 0})).push(Json::array({0, 1}));
  o.set("R", rows);
  EXPECT_EQ(o.dump(2), "{\n  \"R\": [\n    [1, 0],\n    [0, 1]\n  ]\n}");
}

TEST(Json, SetOnNonObjectIsALogicError) {
  Json a = Json::array();
  EXPECT_THROW(a.set("k", 1), std::logic_error);
}

}  // namespace
}  // namespace parapick::common
