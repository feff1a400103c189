#include "importers/porto_reader.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace routepref::importers {
namespace {

std::string write(const std::string& name, const std::string& text) {
    const auto p =
        (std::filesystem::temp_directory_path() / ("routepref_porto_" + name + ".csv")).string();
    std::ofstream(p) << text;
    return p;
}

const std::string kHeader =
    "TRIP_ID,CALL_TYPE,ORIGIN_CALL,ORIGIN_STAND,TAXI_ID,TIMESTAMP,DAY_TYPE,MISSING_DATA,POLYLINE\n";

TEST(PortoReader, ReadsPolylinesEveryFifteenSeconds) {
    const auto trips = read_porto_csv(
        write("good", kHeader + "1,C,,,20000589,1372636858,A,False,\"[[-8.618643,41.141412],[-8."
                                "618499,41.141376],[-8.620326,41.14251]]\"\n"
                                "2,B,,7,20000596,1372637303,A,False,\"[]\"\n"));
    ASSERT_EQ(trips.size(), 2u);
    ASSERT_EQ(trips[0].points.size(), 3u);
    EXPECT_DOUBLE_EQ(trips[0].points[1].lon, -8.618499);  // from_chars: no precision lost
    EXPECT_DOUBLE_EQ(trips[0].points[1].lat, 41.141376);
    EXPECT_DOUBLE_EQ(trips[0].points[2].t, 1372636858.0 + 30);
    EXPECT_TRUE(trips[1].points.empty());
    EXPECT_EQ(trips[1].line, 3u);
}

TEST(PortoReader, BadRowsNameFileLineAndRow) {
    try {
        read_porto_csv(
            write("bad", kHeader + "1,C,,,2,1372636858,A,False,\"[[-8.6,41.1],[-8.6,x]]\"\n"));
        FAIL() << "expected a ParseError";
    } catch (const ParseError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("routepref_porto_bad.csv:2: POLYLINE has 'x'"), std::string::npos)
            << what;
        EXPECT_NE(what.find("1,C,,,2,1372636858"), std::string::npos) << what;
    }
    EXPECT_THROW(read_porto_csv(write("nohdr", "A,B\n1,2\n")), ParseError);
}

}  // namespace
}  // namespace routepref::importers
