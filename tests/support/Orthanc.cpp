#include "support/Orthanc.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/Error.h"
#include "core/Process.h"

namespace clearview::test {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

int freePort() {
    const int s = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    socklen_t len = sizeof a;
    if (::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
        ::close(s);
        return 0;
    }
    ::close(s);
    return ntohs(a.sin_port);
}

HttpReply http(int port, const std::string& method, const std::string& path,
               const std::string& body, const std::string& type) {
    HttpReply r;
    const int s = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(uint16_t(port));
    if (::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        ::close(s);
        return r;
    }
    std::string request = method + " " + path + " HTTP/1.0\r\nHost: localhost\r\n" +
                          "Content-Type: " + type +
                          "\r\nContent-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
    for (std::size_t sent = 0; sent < request.size();) {
        const ssize_t n = ::send(s, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
        if (n <= 0)
            break;
        sent += std::size_t(n);
    }
    std::string reply;
    char buf[65536];
    for (ssize_t n; (n = ::recv(s, buf, sizeof buf, 0)) > 0;)
        reply.append(buf, std::size_t(n));
    ::close(s);
    const auto space = reply.find(' ');
    const auto end = reply.find("\r\n\r\n");
    if (space == std::string::npos || end == std::string::npos)
        return r;
    r.status = std::atoi(reply.c_str() + space + 1);
    r.body = reply.substr(end + 4);
    return r;
}

std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

Orthanc::Orthanc(std::string dir, std::string aet, std::string ourAet)
    : dir_(std::move(dir)), aet_(std::move(aet)), ourAet_(std::move(ourAet)) {
    for (const char* f : {kExecutable, kDicomWebPlugin})
        if (!fs::exists(f)) {
            skipReason_ = std::string(f) +
                          " is not installed (Debian's orthanc and orthanc-dicomweb: bash "
                          "scripts/clearview.sh test)";
            return;
        }
    fs::remove_all(dir_);
    fs::create_directories(fs::path(dir_) / "storage");
    dicomPort_ = freePort();
    httpPort_ = freePort();
    movePort_ = freePort();
    while (httpPort_ == dicomPort_)
        httpPort_ = freePort();
    while (movePort_ == dicomPort_ || movePort_ == httpPort_)
        movePort_ = freePort();
    const std::string storage = (fs::path(dir_) / "storage").string();
    const json config = {
        {"Name", "ClearView test archive"},
        {"StorageDirectory", storage},
        {"IndexDirectory", storage},
        {"DicomAet", aet_},
        {"DicomPort", dicomPort_},
        {"HttpPort", httpPort_},
        {"RemoteAccessAllowed", false},
        {"AuthenticationEnabled", false},
        {"DicomCheckCalledAet", true},
        {"Plugins", json::array({kDicomWebPlugin})},
        {"DicomWeb", {{"Enable", true}, {"Root", "/dicom-web/"}, {"EnableWado", false}}},
        {"SaveJobs", false},
        {"DicomModalities", {{"clearview", {ourAet_, "127.0.0.1", movePort_}}}}};
    std::ofstream(fs::path(dir_) / "orthanc.json") << config.dump(2);
    start();
}

Orthanc::~Orthanc() {
    stop();
}

bool Orthanc::start() {
    if (!skipReason_.empty())
        return false;
    if (pid_ > 0)
        return true;
    problem_.clear();
    const std::string log = (fs::path(dir_) / "orthanc.log").string();
    const std::string cfg = (fs::path(dir_) / "orthanc.json").string();
    ProcessOptions options;
    options.out = ChildStream::appendTo(log);
    options.err = ChildStream::appendTo(log);
    options.parentDeathSignal = SIGKILL;  // never outlives the test
    try {
        pid_ = startProcess({kExecutable, cfg}, options);
    } catch (const Error& e) {
        problem_ = std::string("Orthanc did not start: ") + e.what();
        return false;
    }
    const auto until = Clock::now() + std::chrono::seconds(30);
    while (http(httpPort_, "GET", "/system").status != 200) {
        if (const std::optional<ChildEnd> end = pollProcess(pid_)) {
            problem_ = "Orthanc did not start (" + end->describe() + "): " + slurp(log);
            pid_ = -1;
            return false;
        }
        if (Clock::now() > until) {
            problem_ = "Orthanc did not start within 30 s: " + slurp(log);
            stop();
            return false;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return true;
}

void Orthanc::stop() {
    if (pid_ <= 0)
        return;
    try {
        stopProcess(pid_, std::chrono::seconds(10));
    } catch (const Error&) {
        // Waited for elsewhere already: there is nothing left to stop.
    }
    pid_ = -1;
}

void Orthanc::pause() {
    if (pid_ > 0)
        ::kill(pid_, SIGSTOP);
}

void Orthanc::resume() {
    if (pid_ > 0)
        ::kill(pid_, SIGCONT);
}

std::string Orthanc::dicomNode() const {
    return aet_ + "@127.0.0.1:" + std::to_string(dicomPort_);
}

std::string Orthanc::dicomWebUrl() const {
    return "http://127.0.0.1:" + std::to_string(httpPort_) + "/dicom-web";
}

std::string Orthanc::upload(const std::string& file) const {
    const HttpReply r = http(httpPort_, "POST", "/instances", slurp(file), "application/dicom");
    if (r.status != 200)
        throw std::runtime_error("Orthanc refused " + file + ": " + std::to_string(r.status) + " " +
                                 r.body);
    return json::parse(r.body).value("ParentStudy", "");
}

std::string Orthanc::studyId(const std::string& studyUid) const {
    const HttpReply r =
        http(httpPort_, "POST", "/tools/find",
             json{{"Level", "Study"}, {"Query", {{"StudyInstanceUID", studyUid}}}}.dump());
    if (r.status != 200)
        return {};
    const json ids = json::parse(r.body, nullptr, false);
    return ids.is_array() && ids.size() == 1 ? ids[0].get<std::string>() : std::string();
}

std::size_t Orthanc::instancesOfStudy(const std::string& studyUid) const {
    const std::string id = studyId(studyUid);
    if (id.empty())
        return 0;
    const json j =
        json::parse(http(httpPort_, "GET", "/studies/" + id + "/instances").body, nullptr, false);
    return j.is_array() ? j.size() : 0;
}

}  // namespace clearview::test
