// clearview-render against archives that misbehave (docs/CLI.md, Archives): a hostile DICOMweb
// service started here on loopback (tests/support/HostileServer.h) and a DIMSE peer that goes
// silent mid-association. One case a class: an endless WADO-RS part and endless parts, a 1-byte/s
// trickle, deep and huge JSON, markup and terminal codes in error messages, credentials in the
// URL, redirects to another host, wrong-typed QIDO values, ".." UIDs, gzip bodies, 2000 studies
// for --find's limit, a failing series search, a refused STOW-RS. Each asserts the exit status,
// the message naming the archive (its credentials masked), the time it took, and that nothing was
// stored. The instances served are the shared 28-slice Philips series.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/Error.h"
#include "core/Process.h"
#include "io/net/Archive.h"
#include "io/net/DicomWebArchive.h"
#include "io/net/StudyStore.h"
#include "support/Files.h"
#include "support/HostileServer.h"
#include "support/ImageCompare.h"
#include "support/Orthanc.h"
#include "support/RunCli.h"

namespace clearview::test {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

const char* kBoundary = "cvHostileBoundary";

std::string multipartHead() {
    return "HTTP/1.1 200 OK\r\nContent-Type: multipart/related; type=\"application/dicom\"; "
           "boundary=" +
           std::string(kBoundary) + "\r\nConnection: close\r\n\r\n";
}
std::string part(const std::string& bytes) {
    return "--" + std::string(kBoundary) + "\r\nContent-Type: application/dicom\r\n\r\n" + bytes +
           "\r\n";
}
std::string closing() {
    return "--" + std::string(kBoundary) + "--\r\n";
}

// clearview-render with `args` (its output dropped): its peak resident memory in KiB, and its
// exit status through `status`.
long peakMemoryKb(const std::vector<std::string>& args, int& status) {
    std::vector<std::string> all = {CLEARVIEW_RENDER_EXE};
    all.insert(all.end(), args.begin(), args.end());
    const ChildEnd end = runProcess(all);
    status = end.status();
    return end.peakRssKb;
}

// What the service does for each kind of request; unset ones answer as a good service would.
struct Routes {
    HostileServer::Handler studies = {}, series = {}, wado = {}, stow = {};
};

class HostileArchiveTest : public ::testing::Test {
  protected:
    static inline fs::path dir;
    static inline std::string studyUid, seriesUid;
    static inline std::vector<std::string> instances;  // the series' files, as bytes
    static inline int stores = 0;

    static void SetUpTestSuite() {
        if (!haveSharedData())
            return;  // every test skips (SetUp)
        dir = fs::temp_directory_path() / ("cv-hostile-" + std::to_string(::getpid()));
        fs::remove_all(dir);
        fs::create_directories(dir);
        const std::string folder = sharedData("ct/philips-phantom-5mm");
        std::vector<fs::path> files;
        for (const auto& f : fs::directory_iterator(folder))
            files.push_back(f.path());
        std::sort(files.begin(), files.end());
        for (const fs::path& f : files) {
            const std::string bytes = slurp(f.string());
            if (bytes.size() > 132 && bytes.compare(128, 4, "DICM") == 0 &&
                bytes.substr(0, 512).find("1.2.840.10008.1.3.10") == std::string::npos)
                instances.push_back(bytes);  // not the folder's DICOMDIR
        }
        const CliResult info = runCli({"--dicom", folder, "--info"});
        ASSERT_EQ(info.status, 0) << info.err;
        const json j = json::parse(info.out);
        studyUid = j["study_uid"];
        seriesUid = j["series_uid"];
    }
    static void TearDownTestSuite() {
        if (!dir.empty())
            fs::remove_all(dir);
    }

    void SetUp() override {
        REQUIRE_SHARED_DATA();
        ASSERT_EQ(instances.size(), 28u) << "the shared series";
    }

    static fs::path newStore() { return dir / ("store-" + std::to_string(stores++)); }

    // A service answering as `routes` says, the rest as a good one holding the series.
    static HostileServer::Handler service(const Routes& routes) {
        return [routes](const HttpRequest& r, Responder& out) {
            const std::string& t = r.target;
            if (r.method == "POST") {
                if (routes.stow)
                    return routes.stow(r, out);
                out.send(httpAnswer(500, "No", "text/plain", "no STOW here"));
            } else if (t.find("/series?") != std::string::npos) {
                if (routes.series)
                    return routes.series(r, out);
                out.send(dicomJsonAnswer("[" + seriesItem(seriesUid, 201, 28) + "]"));
            } else if (t.find("/studies?") != std::string::npos) {
                if (routes.studies)
                    return routes.studies(r, out);
                out.send(dicomJsonAnswer("[" + studyItem(studyUid) + "]"));
            } else {
                if (routes.wado)
                    return routes.wado(r, out);
                out.send(multipartHead());
                for (const std::string& i : instances)
                    if (!out.send(part(i)))
                        return;
                out.send(closing());
            }
        };
    }

    // Nothing of the study in the store: no file in it, none left in its staging folders.
    static void expectNothingStored(const fs::path& store) {
        EXPECT_EQ(filesUnder(store / "studies"), 0) << store;
        EXPECT_EQ(filesUnder(store / "incoming"), 0) << store;
        if (fs::exists(store / "index.sqlite")) {
            io::net::StudyStore s(store.string());
            EXPECT_EQ(s.counts().files, 0);
            EXPECT_FALSE(s.find(studyUid));
        }
    }

    // Exit 3 within `seconds`, the message naming `label` and saying `what`, nothing stored.
    static void expectRefused(const CliResult& r, const std::string& label, const std::string& what,
                              double seconds, const fs::path& store = {}) {
        EXPECT_EQ(r.status, 3) << r.err;
        EXPECT_NE(r.err.find(label), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
        EXPECT_LT(r.seconds, seconds) << r.err;
        if (!store.empty())
            expectNothingStored(store);
        std::printf("  %.2f s: %s", r.seconds, r.err.c_str());
    }

    static CliResult retrieve(const std::string& url, const fs::path& store,
                              std::vector<std::string> more = {}) {
        std::vector<std::string> args = {"--dicomweb", url,      "--store",   store.string(),
                                         "--study",    studyUid, "--timeout", "3"};
        args.insert(args.end(), more.begin(), more.end());
        return runCli(args);
    }
    static CliResult find(const std::string& url, std::vector<std::string> more = {}) {
        std::vector<std::string> args = {"--dicomweb",   url,         "--find",
                                         "PatientID=P*", "--timeout", "3"};
        args.insert(args.end(), more.begin(), more.end());
        return runCli(args);
    }
};

// An endless part: cut at the instance cap. Endless whole instances: cut at the count the search
// announced, or (none announced) at the transfer cap.
TEST_F(HostileArchiveTest, EndlessPartsAreCutAtTheirCaps) {
    {
        const HostileServer web(service({.wado = [](const HttpRequest&, Responder& out) {
            out.send(multipartHead() + "--" + kBoundary +
                     "\r\nContent-Type: application/dicom\r\n\r\n" + instances[0]);
            const std::string junk(1 << 16, 'x');
            while (out.send(junk)) {
            }
        }}));
        const fs::path store = newStore();
        const CliResult r = retrieve(web.url(), store, {"--max-instance-mb", "4"});
        expectRefused(r, web.url(), "larger than 4 MB (--max-instance-mb 4)", 10, store);
        EXPECT_LT(web.mostSent(), std::size_t(64) << 20) << "the transfer went on";
    }
    for (const bool announced : {true, false}) {
        const HostileServer web(service(
            {.series =
                 [announced](const HttpRequest&, Responder& out) {
                     out.send(dicomJsonAnswer("[" + seriesItem(seriesUid, 201, announced ? 2 : -1) +
                                              "]"));
                 },
             .wado =
                 [](const HttpRequest&, Responder& out) {
                     out.send(multipartHead());
                     for (std::size_t i = 0; out.send(part(instances[i % instances.size()])); ++i) {
                     }
                 }}));
        const fs::path store = newStore();
        const CliResult r = retrieve(web.url(), store, {"--max-transfer-mb", "3"});
        expectRefused(r, web.url(),
                      announced ? "more instances than the 2 its series search announced"
                                : "more than the 3 MB its answer may be (--max-transfer-mb 3)",
                      10, store);
    }
}

// A byte a second (faster than the timeout between bytes, slower than the least rate): the
// search and the retrieve end soon after the timeout.
TEST_F(HostileArchiveTest, ATrickleEndsSoonAfterTheTimeout) {
    const std::string body = "[" + studyItem(studyUid) + "]";
    {
        const HostileServer web(service({.studies = [body](const HttpRequest&, Responder& out) {
            out.send(
                "HTTP/1.1 200 OK\r\nContent-Type: application/dicom+json\r\n"
                "Connection: close\r\n\r\n");
            out.trickle(body, 1.0);
        }}));
        expectRefused(find(web.url()), web.url(), "answered too slowly", 3 + 2.5);
    }
    {
        const HostileServer web(service({.wado = [](const HttpRequest&, Responder& out) {
            out.send(multipartHead());
            out.trickle(part(instances[0]), 1.0);
        }}));
        const fs::path store = newStore();
        expectRefused(retrieve(web.url(), store), web.url(), "answered too slowly", 3 + 2.5, store);
    }
}

// 16 MB of "[" is refused before it is parsed, in little memory; 100 MB of studies without a
// Content-Length is cut at 64 MB, and one that announces its size at once.
TEST_F(HostileArchiveTest, DeepOrHugeJsonIsRefusedBeforeParsing) {
    const std::string deep(std::size_t(16) << 20, '[');
    {
        const HostileServer web(service({.studies = [&deep](const HttpRequest&, Responder& out) {
            out.send(dicomJsonAnswer(deep));
        }}));
        const CliResult r = find(web.url());
        expectRefused(r, web.url(), "nested deeper than 32 levels", 10);
        int status = -1;
        const long kb = peakMemoryKb({"--dicomweb", web.url(), "--find", "PatientID=P*"}, status);
        std::printf("  16 MB of [: peak memory %ld MB\n", kb >> 10);
        EXPECT_EQ(status, 3);
        EXPECT_GT(kb, 0);
        EXPECT_LT(kb, 400 << 10) << "the answer was parsed";
    }
    std::string huge = "[";
    const std::string item = studyItem(studyUid);
    while (huge.size() < (std::size_t(100) << 20))
        huge += item + ",";
    huge += item + "]";
    for (const bool length : {false, true}) {
        const HostileServer web(
            service({.studies = [&huge, length](const HttpRequest&, Responder& out) {
                out.send(length ? dicomJsonAnswer(huge)
                                : "HTTP/1.1 200 OK\r\nContent-Type: application/dicom+json\r\n"
                                  "Connection: close\r\n\r\n" +
                                      huge);
            }}));
        const CliResult r = find(web.url());
        expectRefused(r, web.url(),
                      length ? "announced an answer of 100 MB" : "more than the 64 MB", 10);
        EXPECT_LT(web.mostSent(), std::size_t(90) << 20);
    }
}

// An error whose message is HTML with an <img>, terminal codes (a window title, a clear screen,
// an OSC 52 clipboard write) and 50 MB of text: the message has no control character and is
// short.
TEST_F(HostileArchiveTest, ErrorMessagesLoseControlCodesAndAreCut) {
    const std::string evil =
        "<b>bold</b><img src=\"file:///etc/passwd\"> \x1b]0;owned\x07\x1b[2J"
        "\x1b]52;c;ZXZpbA==\x07\xc2\x9b"
        "31m\xe2\x80\xaeright-to-left";
    const std::string message = "{\"Message\": \"" + evil + std::string(50 << 20, 'A') + "\"}";
    const HostileServer web(service({.studies = [&message](const HttpRequest&, Responder& out) {
        out.send(httpAnswer(400, "Bad\x1b[31mRequest", "application/json", message));
    }}));
    const CliResult r = find(web.url());
    expectRefused(r, web.url(), "answered 400 Bad[31mRequest", 10);
    EXPECT_NE(r.err.find("<img src="), std::string::npos) << "the text is kept, as text";
    EXPECT_LT(r.err.size(), 2000u);
    for (char c : r.err)
        EXPECT_TRUE(c == '\n' || static_cast<unsigned char>(c) >= 0x20) << int(c);
    for (const char* bad : {"\x7f", "\xc2\x9b", "\xe2\x80\xae"})
        EXPECT_EQ(r.err.find(bad), std::string::npos);
}

// http://user:password@host: the password never shows, in an error, in --find's JSON, in the
// retrieve's log, or in a usage error; the service is still given it.
TEST_F(HostileArchiveTest, CredentialsInTheUrlAreMasked) {
    const HostileServer web(service({.series = [](const HttpRequest& r, Responder& out) {
        if (r.target.find(studyUid) == std::string::npos)
            out.send(httpAnswer(500, "Broken", "text/plain", "no"));
        else
            out.send(dicomJsonAnswer("[" + seriesItem(seriesUid, 201, 28) + "]"));
    }}));
    const std::string url = web.url("alice:s3cret");
    const std::string shown = web.url("alice:***");
    // --find, one study's series search failing.
    const HostileServer list(
        service({.studies =
                     [](const HttpRequest&, Responder& out) {
                         out.send(dicomJsonAnswer("[" + studyItem("1.2.3") + "]"));
                     },
                 .series =
                     [](const HttpRequest&, Responder& out) {
                         out.send(httpAnswer(500, "Broken", "text/plain", "no"));
                     }}));
    const CliResult f = find(list.url("alice:s3cret"));
    EXPECT_EQ(f.status, 0) << f.err;
    EXPECT_NE(f.out.find(list.url("alice:***")), std::string::npos) << f.out;
    // A retrieve that works: the log names the masked URL.
    const fs::path store = newStore();
    const CliResult ok = retrieve(url, store);
    EXPECT_EQ(ok.status, 0) << ok.err;
    EXPECT_NE(ok.err.find("from " + shown + " over WADO-RS"), std::string::npos) << ok.err;
    // One that fails (no such study).
    const CliResult missing =
        runCli({"--dicomweb", url, "--store", newStore().string(), "--study", "1.2.3.4"});
    EXPECT_EQ(missing.status, 3);
    EXPECT_NE(missing.err.find(shown), std::string::npos) << missing.err;
    // A bad URL (bad usage).
    const CliResult usage =
        runCli({"--dicomweb", "ftp://alice:s3cret@h/x", "--find", "PatientID=X"});
    EXPECT_EQ(usage.status, 2);
    EXPECT_NE(usage.err.find("alice:***@"), std::string::npos) << usage.err;
    for (const CliResult* r : {&f, &ok, &missing, &usage})
        EXPECT_EQ((r->out + r->err).find("s3cret"), std::string::npos) << r->out << r->err;
    bool authorised = false;
    for (const HttpRequest& r : web.requests())
        authorised |= r.header("authorization") == "Basic YWxpY2U6czNjcmV0";  // alice:s3cret
    EXPECT_TRUE(authorised) << "the credentials did not reach the service";
    EXPECT_EQ(io::net::maskedUrl("https://token@h:1/p?q=@x"), "https://***@h:1/p?q=@x");
    EXPECT_EQ(io::net::maskedUrl("http://h/a@b"), "http://h/a@b");
}

// A redirect to another host (127.0.0.2, a loopback address of its own) is refused and that host
// never asked; one on the same host is followed; https never goes to http.
TEST_F(HostileArchiveTest, RedirectsToAnotherHostAreRefused) {
    const HostileServer other(service({}), "127.0.0.2");
    if (other.port() == 0)
        GTEST_SKIP() << "127.0.0.2 cannot be listened on here";
    const std::string there = other.url() + "/studies?PatientID=P*";
    const HostileServer web(service({.studies = [&there](const HttpRequest& r, Responder& out) {
        if (r.target.rfind("/dicom-web/studies", 0) == 0)
            out.send(httpAnswer(302, "Found", "text/plain", "", "Location: " + there + "\r\n"));
    }}));
    expectRefused(find(web.url()), web.url(), "to another host than 127.0.0.1: not followed", 5);
    EXPECT_TRUE(other.targets().empty()) << other.targets().front();

    const HostileServer same(service({.studies = [](const HttpRequest& r, Responder& out) {
        if (r.target.rfind("/dicom-web/", 0) == 0)
            out.send(httpAnswer(301, "Moved", "text/plain", "",
                                "Location: /moved" + r.target.substr(10) + "\r\n"));
        else
            out.send(dicomJsonAnswer("[" + studyItem(studyUid) + "]"));
    }}));
    const CliResult r = find(same.url());
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(json::parse(r.out)["studies"].size(), 1u) << r.out;

    using io::net::redirectProblem;
    EXPECT_EQ(redirectProblem("https://pacs/dw", "http://pacs/dw/x"), "from https to http");
    EXPECT_EQ(redirectProblem("http://pacs/dw", "https://pacs/dw/x"), "");
    EXPECT_EQ(redirectProblem("http://pacs/dw", "/other"), "");
    EXPECT_EQ(redirectProblem("http://pacs/dw", "//evil/x"), "to another host than pacs");
    EXPECT_EQ(redirectProblem("http://pacs/dw", "file:///etc/passwd"), "not an http(s) URL");
}

// QIDO-RS values of the wrong JSON type (a number is no UID, 1.5e308 no Series Number, a person
// name is no number) are refused, naming the attribute.
TEST_F(HostileArchiveTest, WrongTypedValuesAreRefused) {
    struct Case {
        std::string item, said;
    };
    const std::vector<Case> studies = {
        {"{" + attribute("0020000D", "UI", "123456") + "}",
         "Study Instance UID (0020,000D) is a number, not text"},
        {"{" + attribute("0020000D", "UI", "\"" + std::string(300, '9') + "\"") + "}", "not a UID"},
        {studyItem(studyUid, "P1", attribute("00081030", "LO", "1.5e308")),
         "Study Description (0008,1030) is a number, not text"},
        {"{" + attribute("0020000D", "UI", "\"" + studyUid + "\"") + ", " +
             attribute("00100010", "PN", "42") + "}",
         "Patient's Name (0010,0010) is a number, not a person name object"}};
    for (const Case& c : studies) {
        const HostileServer web(service({.studies = [&c](const HttpRequest&, Responder& out) {
            out.send(dicomJsonAnswer("[" + c.item + "]"));
        }}));
        expectRefused(find(web.url()), web.url(), c.said, 5);
    }
    // In a series search: that study's problem in --find, a failed --study.
    const HostileServer web(service({.series = [](const HttpRequest&, Responder& out) {
        out.send(dicomJsonAnswer("[{" + attribute("0020000E", "UI", "\"1.2.3\"") + ", " +
                                 attribute("00200011", "IS", "1.5e308") + "}]"));
    }}));
    const CliResult f = find(web.url());
    ASSERT_EQ(f.status, 0) << f.err;
    const json j = json::parse(f.out);
    EXPECT_NE(j["studies"][0]["series_error"].get<std::string>().find(
                  "Series Number (0020,0011) is 1.5e+308, not a whole number"),
              std::string::npos)
        << f.out;
    const fs::path store = newStore();
    expectRefused(retrieve(web.url(), store), web.url(), "Series Number (0020,0011)", 5, store);
}

// UIDs that would be path or URL segments ("..", letters, 65 digits) are refused before any
// request is made of them.
TEST_F(HostileArchiveTest, UidsThatAreNoUidsAreRefused) {
    for (const std::string& uid :
         std::vector<std::string>{"..", "../../etc", "1.2.a", std::string(65, '1'), "1..2"}) {
        const HostileServer web(service({.studies = [&uid](const HttpRequest&, Responder& out) {
            out.send(dicomJsonAnswer("[" + studyItem(uid) + "]"));
        }}));
        expectRefused(find(web.url()), web.url(), "not a UID", 5);
        for (const std::string& t : web.targets())
            EXPECT_EQ(t.find(".."), std::string::npos) << t;
        const CliResult usage =
            runCli({"--dicomweb", web.url(), "--store", newStore().string(), "--study", uid});
        EXPECT_EQ(usage.status, 2) << uid << ": " << usage.err;
    }
    // A series the search lists as "..": no WADO-RS request is made for it.
    const HostileServer web(service({.series = [](const HttpRequest&, Responder& out) {
        out.send(dicomJsonAnswer("[" + seriesItem("..", 201, 28) + "]"));
    }}));
    const fs::path store = newStore();
    expectRefused(retrieve(web.url(), store), web.url(), "Series Instance UID (0020,000E)", 5,
                  store);
    for (const std::string& t : web.targets())
        EXPECT_EQ(t.find(".."), std::string::npos) << t;
    const CliResult series = runCli({"--dicomweb", web.url(), "--store", newStore().string(),
                                     "--study", studyUid, "--series", "../x"});
    EXPECT_EQ(series.status, 2) << series.err;
}

// A gzip body (said in Content-Encoding, or not said at all) is called what it is.
TEST_F(HostileArchiveTest, AGzipBodyIsSaidToBeOne) {
    const std::string gz =  // the 10-byte gzip header (no file name, no time), then a body
        std::string("\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\x03", 10) + std::string(4000, 'z');
    for (const bool said : {true, false}) {
        const HostileServer web(service({.wado = [&gz, said](const HttpRequest&, Responder& out) {
            out.send(httpAnswer(
                200, "OK",
                "multipart/related; type=\"application/dicom\"; boundary=" + std::string(kBoundary),
                gz, said ? "Content-Encoding: gzip\r\n" : ""));
        }}));
        const fs::path store = newStore();
        expectRefused(retrieve(web.url(), store), web.url(),
                      said ? "in Content-Encoding \"gzip\"" : "gzip-compressed answer", 5, store);
    }
    const HostileServer web(service({.studies = [&gz](const HttpRequest&, Responder& out) {
        out.send(httpAnswer(200, "OK", "application/dicom+json", gz, "Content-Encoding: br\r\n"));
    }}));
    expectRefused(find(web.url()), web.url(), "in Content-Encoding \"br\"", 5);
}

// 2000 matching studies, the limit asked ignored: --find lists 100 (--limit), says there are
// more, and makes 101 requests.
TEST_F(HostileArchiveTest, FindListsAtMostTheLimit) {
    std::string all = "[";
    for (int i = 1; i <= 2000; ++i)
        all += (i > 1 ? "," : "") + studyItem("1.2.3." + std::to_string(i));
    all += "]";
    const HostileServer web(service({.studies = [&all](const HttpRequest&, Responder& out) {
        out.send(dicomJsonAnswer(all));
    }}));
    for (const int limit : {0, 5}) {
        const std::size_t before = web.targets().size();
        const CliResult r =
            find(web.url(), limit ? std::vector<std::string>{"--limit", std::to_string(limit)}
                                  : std::vector<std::string>{});
        ASSERT_EQ(r.status, 0) << r.err;
        const json j = json::parse(r.out);
        const int want = limit ? limit : 100;
        EXPECT_EQ(int(j["studies"].size()), want);
        EXPECT_EQ(j["limit"], want);
        EXPECT_EQ(j["more"], true);
        EXPECT_NE(r.err.find("more studies match than the " + std::to_string(want) + " listed"),
                  std::string::npos)
            << r.err;
        const std::vector<std::string> targets = web.targets();
        EXPECT_EQ(targets.size() - before, std::size_t(want + 1));
        EXPECT_NE(targets[before].find("limit=" + std::to_string(want + 1)), std::string::npos)
            << targets[before];
        std::printf("  --limit %d: %zu requests in %.2f s\n", want, targets.size() - before,
                    r.seconds);
    }
    const CliResult bad = find(web.url(), {"--limit", "0"});
    EXPECT_EQ(bad.status, 2) << bad.err;
}

// One failing series search is that study's series_error, the other studies listed whole; the
// series searches together end with the timeout when each is slow.
TEST_F(HostileArchiveTest, AFailingSeriesSearchIsReportedForItsStudy) {
    {
        const HostileServer web(service(
            {.studies =
                 [](const HttpRequest&, Responder& out) {
                     out.send(dicomJsonAnswer("[" + studyItem("1.2.3.1") + "," +
                                              studyItem("1.2.3.2") + "," + studyItem("1.2.3.3") +
                                              "]"));
                 },
             .series =
                 [](const HttpRequest& r, Responder& out) {
                     if (r.target.find("/1.2.3.2/") != std::string::npos)
                         out.send(httpAnswer(500, "Internal Server Error", "text/plain", "down"));
                     else
                         out.send(dicomJsonAnswer("[" + seriesItem("1.2.4", 1, 3) + "]"));
                 }}));
        const CliResult r = find(web.url());
        ASSERT_EQ(r.status, 0) << r.err;
        const json j = json::parse(r.out);
        ASSERT_EQ(j["studies"].size(), 3u) << r.out;
        for (int i : {0, 2}) {
            EXPECT_EQ(j["studies"][i]["series"].size(), 1u) << r.out;
            EXPECT_FALSE(j["studies"][i].contains("series_error")) << r.out;
        }
        const std::string e = j["studies"][1]["series_error"];
        EXPECT_NE(e.find(web.url()), std::string::npos) << e;
        EXPECT_NE(e.find("500 Internal Server Error"), std::string::npos) << e;
        EXPECT_NE(r.err.find("study 1.2.3.2: its series are not listed"), std::string::npos)
            << r.err;
    }
    {
        std::string ten = "[";
        for (int i = 1; i <= 10; ++i)
            ten += (i > 1 ? "," : "") + studyItem("1.2.3." + std::to_string(i));
        ten += "]";
        const HostileServer web(
            service({.studies = [&ten](const HttpRequest&,
                                       Responder& out) { out.send(dicomJsonAnswer(ten)); },
                     .series =
                         [](const HttpRequest&, Responder& out) {
                             if (out.pause(1.2))
                                 out.send(dicomJsonAnswer("[" + seriesItem("1.2.4", 1, 3) + "]"));
                         }}));
        const CliResult r = find(web.url());
        ASSERT_EQ(r.status, 0) << r.err;
        const json j = json::parse(r.out);
        ASSERT_EQ(j["studies"].size(), 10u);
        int listed = 0, late = 0;
        for (const json& s : j["studies"]) {
            listed += s["series"].size() == 1 ? 1 : 0;
            late += s.contains("series_error") ? 1 : 0;
        }
        EXPECT_GE(listed, 1);
        EXPECT_GE(late, 5) << r.out;
        EXPECT_EQ(listed + late, 10);
        EXPECT_LT(r.seconds, 3 + 3 + 1.5) << "the series searches had 3 s together";
        std::printf("  slow series searches: %d listed, %d not, %.2f s\n", listed, late, r.seconds);
    }
}

// --send to a service that refuses the capture (its failure reason a number no 16 bits hold, as
// text): exit 3 naming the service, no "sent" and no "stoul".
TEST_F(HostileArchiveTest, ARefusedSendSaysSoAndNotSent) {
    const HostileServer web(service({.stow = [](const HttpRequest&, Responder& out) {
        out.send(dicomJsonAnswer(R"({"00081198": {"vr": "SQ", "Value": [{"00081197": )"
                                 R"({"vr": "US", "Value": ["99999999999999999999999"]}}]}})",
                                 409, "Conflict"));
    }}));
    const fs::path store = newStore();
    const CliResult r = runCli({"--dicomweb", web.url(), "--store", store.string(), "--study",
                                studyUid, "--out", (dir / "send.png").string(), "--dicom-sc",
                                (dir / "send.dcm").string(), "--send", "--size", "64x48"});
    EXPECT_EQ(r.status, 3) << r.err;
    EXPECT_NE(r.err.find(web.url()), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("sent "), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("stoul"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("refused to store"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("Failure Reason (0008,1197)"), std::string::npos) << r.err;
}

// A DIMSE peer that takes the connection, answers the A-ASSOCIATE-RQ with the start of an
// A-ASSOCIATE-AC and goes silent: "stopped answering" within the timeout and 2 s.
TEST_F(HostileArchiveTest, ADicomPeerSilentMidAssociationEndsWithinTheTimeout) {
    for (const std::size_t bytes : {std::size_t(0), std::size_t(3), std::size_t(16)}) {
        const SilentDicomPeer peer(bytes);
        const std::string node = "SILENT@127.0.0.1:" + std::to_string(peer.port());
        for (const std::vector<std::string>& args :
             {std::vector<std::string>{"--find", "PatientID=X"},
              std::vector<std::string>{"--study", "1.2.3", "--store", newStore().string()}}) {
            std::vector<std::string> all = {"--pacs", node, "--timeout", "3"};
            all.insert(all.end(), args.begin(), args.end());
            const CliResult r = runCli(all);
            SCOPED_TRACE(std::to_string(bytes) + " bytes, " + args[0]);
            expectRefused(r, node, "stopped answering", 3 + 2);
            EXPECT_GE(r.seconds, 2.5);
        }
        EXPECT_GE(peer.connections(), 2);
    }
}

}  // namespace
}  // namespace clearview::test
