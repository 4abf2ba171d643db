// The multipart/related parser of WADO-RS answers (io/net/Multipart.h) on tricky bodies: the
// boundary split across reads at every byte, a quoted boundary, preamble and epilogue, CRLF and
// near-delimiters inside the data, parts without headers, transport padding; and the bodies it
// must refuse: cut off, without a boundary, a part longer or shorter than its Content-Length,
// a preamble or an epilogue without end. And what an archive's text becomes in our messages
// (io/net/Archive.h: remoteText, isDicomUid).
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/Error.h"
#include "io/net/Archive.h"
#include "io/net/Multipart.h"

namespace clearview::test {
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
    // A preamble, or an epilogue, that does not end: refused after a MB, in any pieces.
    const std::string endless(std::size_t(3) << 20, 'p');
    EXPECT_THROW(parse(kBoundary, endless), InputError);
    EXPECT_THROW(parse(kBoundary, endless, std::vector<std::size_t>(64, 65536)), InputError);
    EXPECT_THROW(parse(kBoundary, "--b0undary-42\r\n\r\nx\r\n--b0undary-42--" + endless),
                 InputError);
    EXPECT_NO_THROW(parse(kBoundary, std::string(1000, 'p') + "\r\n" + b));
}

TEST(RemoteText, ControlCodesGoAndLongTextIsCut) {
    using io::net::remoteText;
    // A window title, a clear screen, OSC 52 (the clipboard), a C1 CSI, DEL, a right-to-left
    // override: none reaches a message; tabs and line breaks become one space.
    EXPECT_EQ(remoteText("a\x1b]0;title\x07"
                         "b\x1b[2Jc\x1b]52;c;eA==\x07\xc2\x9b"
                         "31md\x7f\xe2\x80\xae"
                         "e\t\r\n f"),
              "a]0;titleb[2Jc]52;c;eA==31mde f");
    EXPECT_EQ(remoteText("<img src=\"x.png\">"), "<img src=\"x.png\">") << "text stays text";
    EXPECT_EQ(remoteText("M\xc3\xbcller \xe6\x97\xa5"), "M\xc3\xbcller \xe6\x97\xa5");
    // Bytes that are no UTF-8 (a lone continuation, an overlong '/', a surrogate, a cut
    // sequence) become U+FFFD, one a byte.
    const std::string bad = "\xef\xbf\xbd";
    EXPECT_EQ(remoteText("a\x80"
                         "b\xc0\xaf"
                         "c\xed\xa0\x80"
                         "d\xe6\x97"),
              "a" + bad + "b" + bad + bad + "c" + bad + bad + bad + "d" + bad + bad);
    const std::string huge(50 << 20, 'A');
    const std::string cut = remoteText(huge);
    EXPECT_LT(cut.size(), 350u);
    EXPECT_NE(cut.find("(52428800 bytes in all)"), std::string::npos) << cut;
    // A value keeps its spaces; it only loses its control characters.
    EXPECT_EQ(io::net::remoteValue("DOE^JANE  \x1b[5m"), "DOE^JANE  [5m");
}

TEST(RemoteText, UidsHaveTheUidSyntax) {
    using io::net::isDicomUid;
    for (const char* good : {"1.2.840.10008.1.2.1", "0", "1.2.03", "2.25.1234567890123456789"})
        EXPECT_TRUE(isDicomUid(good)) << good;
    for (const std::string& bad :
         {std::string(), std::string(".."), std::string("../../x"), std::string("1..2"),
          std::string(".1"), std::string("1."), std::string("1.2.a"), std::string("1.2/3"),
          std::string("1.2 3"), std::string(65, '1')})
        EXPECT_FALSE(isDicomUid(bad)) << bad;
    EXPECT_TRUE(isDicomUid(std::string(64, '1')));
}

}  // namespace
}  // namespace clearview::test
