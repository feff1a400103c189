#include "importers/trace_readers.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace routepref::importers {
namespace {

std::string write(const std::string& name, const std::string& text) {
    const auto p = (std::filesystem::temp_directory_path() / ("routepref_traces_" + name)).string();
    std::ofstream(p) << text;
    return p;
}

const std::string kHeader =
    "TRIP_ID,CALL_TYPE,ORIGIN_CALL,ORIGIN_STAND,TAXI_ID,TIMESTAMP,DAY_TYPE,MISSING_DATA,POLYLINE\n";

TEST(PortoReader, ReadsPolylinesEveryFifteenSeconds) {
    const auto trips = read_porto_csv(write(
        "good.csv", kHeader + "1,C,,,20000589,1372636858,A,False,\"[[-8.618643,41.141412],[-8."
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
            write("bad.csv", kHeader + "1,C,,,2,1372636858,A,False,\"[[-8.6,41.1],[-8.6,x]]\"\n"));
        FAIL() << "expected a ParseError";
    } catch (const ParseError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("routepref_traces_bad.csv:2: POLYLINE has 'x'"), std::string::npos)
            << what;
        EXPECT_NE(what.find("1,C,,,2,1372636858"), std::string::npos) << what;
    }
    EXPECT_THROW(read_porto_csv(write("nohdr.csv", "A,B\n1,2\n")), ParseError);
}

TEST(TraceReaders, SkipBadLeavesOutMalformedRowsAndReportsEach) {
    const auto path = write("skip.csv",
                            "id,time,lat,lon\n"
                            "a,0,41.1,-8.6\n"
                            "a,1,91.5,-8.6\n"  // line 3: latitude out of range
                            "a,2,41.2,-8.7\n"
                            "b,yesterday,41.3,-8.8\n"  // line 5: time not understood
                            "b,3,41.3\n"               // line 6: a field short
                            "b,4,41.4,-8.9\n");
    EXPECT_THROW(read_csv_traces(path), ParseError);
    std::vector<ParseError> skipped;
    const auto traces = read_csv_traces(path, {}, &skipped);
    ASSERT_EQ(traces.size(), 2u);
    EXPECT_EQ(traces[0].points.size(), 2u);
    EXPECT_EQ(traces[1].points.size(), 1u);
    ASSERT_EQ(skipped.size(), 3u);
    EXPECT_EQ(skipped[0].line(), 3u);
    EXPECT_EQ(skipped[1].line(), 5u);
    EXPECT_EQ(skipped[2].line(), 6u);
    EXPECT_NE(std::string(skipped[1].what()).find("in row: 'b,yesterday"), std::string::npos);

    const auto gpx = write("skip.gpx",
                           "<gpx><trk><trkseg>\n"
                           "<trkpt lat=\"41.1\" lon=\"-8.6\"><time>10</time></trkpt>\n"
                           "<trkpt lat=\"x\" lon=\"-8.6\"><time>11</time></trkpt>\n"
                           "<trkpt lat=\"41.2\" lon=\"-8.6\"><time>12</time></trkpt>\n"
                           "</trkseg></trk></gpx>\n");
    skipped.clear();
    const auto g = read_gpx(gpx, &skipped);
    ASSERT_EQ(g.size(), 1u);
    EXPECT_EQ(g[0].points.size(), 2u);
    ASSERT_EQ(skipped.size(), 1u);
    EXPECT_EQ(skipped[0].line(), 3u);
}

TEST(TraceReaders, CsvSpeedAndHeadingWhenPresent) {
    const auto with = read_csv_traces(write("speed.csv",
                                            "id,time,lat,lon,speed,heading\n"
                                            "a,0,41.1,-8.6,12.5,270\n"
                                            "a,1,41.1,-8.6,,\n"));
    ASSERT_EQ(with.size(), 1u);
    EXPECT_DOUBLE_EQ(with[0].points[0].speed, 12.5);
    EXPECT_DOUBLE_EQ(with[0].points[0].heading, 270);
    EXPECT_TRUE(std::isnan(with[0].points[1].speed));  // empty field: not known
    const auto without = read_csv_traces(write("nospeed.csv", "id,time,lat,lon\na,0,41.1,-8.6\n"));
    EXPECT_TRUE(std::isnan(without[0].points[0].speed));
    EXPECT_THROW(
        read_csv_traces(write("badspeed.csv", "id,time,lat,lon,speed\na,0,41.1,-8.6,fast\n")),
        ParseError);
}

TEST(TraceReaders, IsoAndUnixTimes) {
    double t = 0;
    ASSERT_TRUE(parse_time("2013-07-01T00:00:58Z", t));
    EXPECT_DOUBLE_EQ(t, 1372636858);  // the Porto data's first TIMESTAMP
    ASSERT_TRUE(parse_time("2013-07-01 02:00:58.25+02:00", t));
    EXPECT_DOUBLE_EQ(t, 1372636858.25);
    ASSERT_TRUE(parse_time("1372636858", t));
    EXPECT_DOUBLE_EQ(t, 1372636858);
    ASSERT_TRUE(parse_time("2000-02-29T12:00:00Z", t));
    EXPECT_DOUBLE_EQ(t, 951825600);
    EXPECT_FALSE(parse_time("2013-13-01T00:00:00Z", t));
    EXPECT_FALSE(parse_time("yesterday", t));
}

TEST(TraceReaders, CsvGroupsByIdSortsByTimeAndMapsColumns) {
    const auto traces = read_csv_traces(write("a.csv",
                                              "vehicle,when,speed,latitude,longitude\n"
                                              "b,2013-07-01T00:01:00Z,3,41.15,-8.61\n"
                                              "a,1372636860,0,41.141376,-8.618499\n"
                                              "a,1372636858,0,41.141412,-8.618643\n"),
                                        {"vehicle", "when", "latitude", "longitude"});
    ASSERT_EQ(traces.size(), 2u);
    EXPECT_EQ(traces[0].id, "b");
    ASSERT_EQ(traces[1].points.size(), 2u);
    EXPECT_DOUBLE_EQ(traces[1].points[0].t, 1372636858);  // sorted by time
    EXPECT_DOUBLE_EQ(traces[1].points[0].lon, -8.618643);
    try {
        read_csv_traces(
            write("b.csv", "id,time,lat,lon\n1,1372636858,41.1,-8.6\n1,1372636860,41.1,east\n"));
        FAIL() << "expected a ParseError";
    } catch (const ParseError& e) {
        EXPECT_NE(std::string(e.what()).find(
                      "routepref_traces_b.csv:3: lon 'east' is not a longitude in row: '"
                      "1,1372636860,41.1,east"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_THROW(read_csv_traces(write("c.csv", "id,lat,lon\n")), ParseError);  // no time column
}

TEST(TraceReaders, Gpx) {
    const auto traces = read_gpx(write(
        "a.gpx",
        "<?xml version=\"1.0\"?>\n<gpx version=\"1.1\">\n<trk><name>ride</name><trkseg>\n"
        "<trkpt lat=\"41.141412\" lon=\"-8.618643\"><time>2013-07-01T00:00:58Z</time></trkpt>\n"
        "<trkpt lat=\"41.141376\" lon=\"-8.618499\"><time>2013-07-01T00:01:13Z</time></trkpt>\n"
        "</trkseg></trk>\n</gpx>\n"));
    ASSERT_EQ(traces.size(), 1u);
    EXPECT_EQ(traces[0].id, "ride");
    ASSERT_EQ(traces[0].points.size(), 2u);
    EXPECT_DOUBLE_EQ(traces[0].points[1].t - traces[0].points[0].t, 15);
    EXPECT_DOUBLE_EQ(traces[0].points[0].lat, 41.141412);
    try {
        read_gpx(write(
            "b.gpx",
            "<gpx>\n<trk><trkseg>\n<trkpt lat=\"41.1\" lon=\"-8.6\"><time>noon</time></trkpt>\n"
            "</trkseg></trk></gpx>\n"));
        FAIL() << "expected a ParseError";
    } catch (const ParseError& e) {
        EXPECT_NE(std::string(e.what()).find("routepref_traces_b.gpx:3: <trkpt> time 'noon'"),
                  std::string::npos)
            << e.what();
    }
}

TEST(TraceReaders, SumoFcd) {
    const auto traces =
        read_fcd(write("a.fcd.xml",
                       "<fcd-export>\n<timestep time=\"0.00\">\n<vehicle id=\"v0\" x=\"13.5\" "
                       "y=\"52.4\"/>\n</timestep>\n"
                       "<timestep time=\"1.00\">\n<vehicle id=\"v0\" x=\"13.6\" y=\"52.5\"/>\n"
                       "<vehicle id=\"v1\" x=\"13.7\" y=\"52.6\"/>\n</timestep>\n</fcd-export>\n"));
    ASSERT_EQ(traces.size(), 2u);
    EXPECT_EQ(traces[0].points.size(), 2u);
    EXPECT_DOUBLE_EQ(traces[0].points[1].lon, 13.6);
    EXPECT_EQ(traces[1].line, 7u);
    EXPECT_THROW(
        read_fcd(write("b.fcd.xml", "<fcd-export>\n<timestep time=\"x\"/>\n</fcd-export>\n")),
        ParseError);
}

}  // namespace
}  // namespace routepref::importers
