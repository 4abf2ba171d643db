// The multipart/related parser of WADO-RS answers (io/net/Multipart.h) on tricky bodies: the
// boundary split across reads at every byte, a quoted boundary, preamble and epilogue, CRLF and
// near-delimiters inside the data, parts without headers, transport padding; and the bodies it
// must refuse: cut off, without a boundary, a part longer or shorter than its Content-Length.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/data/Error.h"
#include "io/net/Multipart.h"

namespace cv::test {
namespace {

using io::net::MultipartParser;
using io::net::PartHeaders;

struct Part {
    PartHeaders headers;
    std::string data;
    bool ended = false;
};

// Parses `body` fed in pieces of the given sizes (the rest in one piece at the end).
std::vector<Part> parse(const std::string& boundary, const std::string& body,
                        const std::vector<std::size_t>& pieces = {}) {
    std::vector<Part> parts;
    MultipartParser p(boundary,
                      {[&](const PartHeaders& h) {
                           parts.push_back({h, "", false});
                       },
                       [&](const char* d, std::size_t n) {
                           ASSERT_FALSE(parts.empty());
                           ASSERT_FALSE(parts.back().ended);
                           parts.back().data.append(d, n);
                       },
                       [&] { parts.back().ended = true; }},
                      "test");
    std::size_t at = 0;
    for (std::size_t n : pieces) {
        n = std::min(n, body.size() - at);
        p.feed(body.data() + at, n);
        at += n;
    }
    p.feed(body.data() + at, body.size() - at);
    p.finish();
    return parts;
}

const std::string kBoundary = "b0undary-42";
// Data that holds CRLFs, a "--" line, NULs and the delimiter's beginnings without its end.
const std::string kTricky = std::string("\r\n--b0undary-4\r\n\r\n--\0\x01\r\n", 20) +
                            "\r\n--b0undary-4x\r\n-- b0undary-42\r";

std::string body() {
    return "This is the preamble, to be ignored.\r\n--b0undary-42\r\n"
           "Content-Type: application/dicom\r\nContent-Length: " +
           std::to_string(kTricky.size()) + "\r\nX-Folded: first\r\n  second\r\n\r\n" + kTricky +
           "\r\n--b0undary-42 \t\r\n"  // transport padding after the boundary
           "\r\n"                      // a part without headers
           "second part\r\n--b0undary-42--\r\nThe epilogue, ignored too. --b0undary-42\r\n";
}

void expectParts(const std::vector<Part>& parts) {
    ASSERT_EQ(parts.size(), 2u);
    EXPECT_EQ(parts[0].headers.at("content-type"), "application/dicom");
    EXPECT_EQ(parts[0].headers.at("x-folded"), "first second");
    EXPECT_EQ(parts[0].data, kTricky);
    EXPECT_TRUE(parts[0].ended);
    EXPECT_TRUE(parts[1].headers.empty());
    EXPECT_EQ(parts[1].data, "second part");
    EXPECT_TRUE(parts[1].ended);
}

TEST(Multipart, PartsOfATrickyBodyWholeAndByteByByte) {
    const std::string b = body();
    expectParts(parse(kBoundary, b));
    expectParts(parse(kBoundary, b, std::vector<std::size_t>(b.size(), 1)));
}

TEST(Multipart, EverySplitIntoTwoReads) {
    const std::string b = body();
    for (std::size_t i = 0; i <= b.size(); ++i) {
        SCOPED_TRACE(i);
        expectParts(parse(kBoundary, b, {i}));
    }
}

TEST(Multipart, BoundaryFromTheContentType) {
    EXPECT_EQ(
        io::net::contentTypeParameter(
            "multipart/related; type=\"application/dicom\"; boundary=\"a:b c;d\"", "boundary"),
        "a:b c;d");
    EXPECT_EQ(io::net::contentTypeParameter(
                  "Multipart/Related;TYPE=application/dicom;Boundary=xyz ; start=1", "boundary"),
              "xyz");
    EXPECT_EQ(io::net::contentTypeParameter("Multipart/Related; boundary=x", ""),
              "multipart/related");
    EXPECT_EQ(io::net::contentTypeParameter("multipart/related; type=a", "boundary"), "");
    // A quoted boundary with characters a token cannot have, used as given.
    const std::string q = "a:b c;d";
    const std::string b = "--" + q + "\r\n\r\nx\r\n--" + q + "--";
    const std::vector<Part> parts = parse(q, b);
    ASSERT_EQ(parts.size(), 1u);
    EXPECT_EQ(parts[0].data, "x");
}

TEST(Multipart, BadBodiesAreRefused) {
    const std::string b = body();
    // Cut off anywhere before the close delimiter.
    for (const std::size_t cut :
         {std::size_t(0), std::size_t(20), b.find("Content-Type"), b.find(kTricky) + 5,
          b.find("second part") + 3, b.find("--b0undary-42--") + 4})
        EXPECT_THROW(parse(kBoundary, b.substr(0, cut)), InputError) << cut;
    EXPECT_THROW(parse("other", b), InputError) << "the boundary never comes";
    EXPECT_THROW(parse(kBoundary,
                       "--b0undary-42\r\nContent-Length: 5\r\n\r\n1234\r\n"
                       "--b0undary-42--"),
                 InputError)
        << "shorter than its Content-Length";
    EXPECT_THROW(parse(kBoundary,
                       "--b0undary-42\r\nContent-Length: 3\r\n\r\n1234\r\n"
                       "--b0undary-42--"),
                 InputError)
        << "longer than its Content-Length";
    EXPECT_THROW(parse(kBoundary, "--b0undary-42junk\r\n\r\nx\r\n--b0undary-42--"), InputError);
    EXPECT_THROW(parse(kBoundary, "--b0undary-42\r\nno colon here\r\n\r\nx\r\n--b0undary-42--"),
                 InputError);
    EXPECT_THROW(parse(std::string(71, 'x'), b), InputError) << "a boundary over 70 characters";
}

}  // namespace
}  // namespace cv::test
