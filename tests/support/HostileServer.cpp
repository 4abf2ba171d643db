#include "support/HostileServer.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>

namespace clearview::test {

namespace {

using Clock = std::chrono::steady_clock;

std::string lower(std::string s) {
    for (char& c : s)
        c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// A listening socket on `address` at a free port; the port through `port`.
int listenOn(const std::string& address, int& port) {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const int one = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    ::inet_pton(AF_INET, address.c_str(), &a.sin_addr);
    socklen_t len = sizeof a;
    if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd, 16) != 0 ||
        ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
        ::close(fd);
        port = 0;
        return -1;
    }
    port = ntohs(a.sin_port);
    return fd;
}

// Waits up to `ms` for `fd` to be ready for `events`; false on timeout.
bool ready(int fd, short events, int ms) {
    pollfd p{fd, events, 0};
    return ::poll(&p, 1, ms) > 0;
}

// Sends all of `bytes` unless `stop` is set or the peer goes.
bool sendAll(int fd, const char* bytes, std::size_t n, const std::atomic<bool>& stop) {
    while (n > 0) {
        if (stop)
            return false;
        if (!ready(fd, POLLOUT, 100))
            continue;
        const ssize_t w = ::send(fd, bytes, n, MSG_NOSIGNAL | MSG_DONTWAIT);
        if (w < 0 && (errno == EAGAIN || errno == EINTR))
            continue;
        if (w <= 0)
            return false;
        bytes += w;
        n -= std::size_t(w);
    }
    return true;
}

// An HTTP request read whole (its body by Content-Length, up to 64 MB); false when the client
// sent none within 10 s.
bool readRequest(int fd, HttpRequest& r, const std::atomic<bool>& stop) {
    std::string data;
    char buf[65536];
    const auto until = Clock::now() + std::chrono::seconds(10);
    std::size_t need = std::string::npos, head = std::string::npos;
    while ((head == std::string::npos || data.size() < need) && !stop && Clock::now() < until) {
        if (!ready(fd, POLLIN, 100))
            continue;
        const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
        if (n <= 0)
            return false;
        data.append(buf, std::size_t(n));
        if (head == std::string::npos && (head = data.find("\r\n\r\n")) != std::string::npos) {
            const std::string lines = data.substr(0, head);
            const auto first = lines.find("\r\n");
            const std::string line = lines.substr(0, first);
            const auto sp = line.find(' '), sp2 = line.rfind(' ');
            r.method = line.substr(0, sp);
            r.target = line.substr(sp + 1, sp2 - sp - 1);
            r.headers = first == std::string::npos ? "" : lines.substr(first + 2);
            const std::string length = r.header("content-length");
            need = head + 4 +
                   std::min<std::size_t>(std::strtoull(length.c_str(), nullptr, 10), std::size_t(64)
                                                                                         << 20);
        }
    }
    if (head == std::string::npos || data.size() < need)
        return false;
    r.body = data.substr(head + 4, need - head - 4);
    return true;
}

}  // namespace

LoopbackPeer::LoopbackPeer(const std::string& address) {
    listener_ = listenOn(address, port_);
}

LoopbackPeer::~LoopbackPeer() {
    stop();
    if (listener_ >= 0)
        ::close(listener_);
}

void LoopbackPeer::start(std::function<bool(int fd)> onConnection) {
    if (listener_ < 0)
        return;
    thread_ = std::thread([this, onConnection = std::move(onConnection)] {
        while (!stop_) {
            if (!ready(listener_, POLLIN, 50))
                continue;
            const int fd = ::accept4(listener_, nullptr, nullptr, SOCK_CLOEXEC);
            if (fd >= 0 && onConnection(fd))
                ::close(fd);
        }
    });
}

void LoopbackPeer::stop() {
    stop_ = true;
    if (thread_.joinable())
        thread_.join();
}

int connectLoopback(int port) {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(uint16_t(port));
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        ::close(fd);
        return -1;
    }
    return fd;
}

std::string HttpRequest::header(const std::string& name) const {
    const std::string want = lower(name) + ":";
    std::size_t start = 0;
    while (start < headers.size()) {
        std::size_t end = headers.find("\r\n", start);
        if (end == std::string::npos)
            end = headers.size();
        const std::string line = headers.substr(start, end - start);
        if (lower(line.substr(0, want.size())) == want) {
            const auto v = line.find_first_not_of(' ', want.size());
            return v == std::string::npos ? "" : line.substr(v);
        }
        start = end + 2;
    }
    return {};
}

bool Responder::send(const std::string& bytes) {
    if (!sendAll(fd_, bytes.data(), bytes.size(), stopping_))
        return false;
    sent_ += bytes.size();
    return true;
}

bool Responder::trickle(const std::string& bytes, double seconds) {
    for (char c : bytes) {
        if (!send(std::string(1, c)) || !pause(seconds))
            return false;
    }
    return true;
}

bool Responder::pause(double seconds) {
    const auto until = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < until) {
        if (stopping_)
            return false;
        // A client that went shows as readable with nothing to read.
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, 20) > 0) {
            char c;
            if (::recv(fd_, &c, 1, MSG_PEEK | MSG_DONTWAIT) == 0)
                return false;
        }
    }
    return true;
}

HostileServer::HostileServer(Handler handler, const std::string& address)
    : LoopbackPeer(address), handler_(std::move(handler)), address_(address) {
    start([this](int fd) {
        std::lock_guard<std::mutex> lock(mutex_);
        connections_.emplace_back([this, fd] { serve(fd); });
        return false;  // serve() closes it
    });
}

HostileServer::~HostileServer() {
    stop();
    std::vector<std::thread> all;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        all.swap(connections_);
    }
    for (std::thread& t : all)
        t.join();
}

void HostileServer::serve(int fd) {
    HttpRequest r;
    if (readRequest(fd, r, stopFlag())) {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            requests_.push_back(r);
        }
        Responder out(fd, stopFlag());
        handler_(r, out);
        std::size_t most = mostSent_;
        while (out.sent() > most && !mostSent_.compare_exchange_weak(most, out.sent())) {
        }
    }
    ::shutdown(fd, SHUT_RDWR);
    ::close(fd);
}

std::string HostileServer::url(const std::string& credentials) const {
    return "http://" + (credentials.empty() ? "" : credentials + "@") + address_ + ":" +
           std::to_string(port()) + "/dicom-web";
}

std::vector<std::string> HostileServer::targets() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::string> out;
    for (const HttpRequest& r : requests_)
        out.push_back(r.target);
    return out;
}

std::vector<HttpRequest> HostileServer::requests() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return requests_;
}

std::string httpAnswer(int status, const std::string& reason, const std::string& type,
                       const std::string& body, const std::string& moreHeaders) {
    return "HTTP/1.1 " + std::to_string(status) + " " + reason + "\r\nContent-Type: " + type +
           "\r\nContent-Length: " + std::to_string(body.size()) + "\r\n" + moreHeaders +
           "Connection: close\r\n\r\n" + body;
}

std::string dicomJsonAnswer(const std::string& json, int status, const std::string& reason) {
    return httpAnswer(status, reason, "application/dicom+json", json);
}

std::string jsonEscaped(const std::string& text) {
    std::string out;
    for (char c : text) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if (static_cast<unsigned char>(c) < 0x20) {
            char u[8];
            std::snprintf(u, sizeof u, "\\u%04x", unsigned(c));
            out += u;
        } else {
            out += c;
        }
    }
    return out;
}

std::string attribute(const std::string& tag, const std::string& vr, const std::string& value) {
    return "\"" + tag + "\": {\"vr\": \"" + vr + "\", \"Value\": [" + value + "]}";
}

std::string studyItem(const std::string& uid, const std::string& patientId,
                      const std::string& more) {
    return "{" + attribute("0020000D", "UI", "\"" + uid + "\"") + ", " +
           attribute("00100020", "LO", "\"" + patientId + "\"") + ", " +
           attribute("00100010", "PN", "{\"Alphabetic\": \"DOE^JANE\"}") + ", " +
           attribute("00080020", "DA", "\"20240101\"") + (more.empty() ? "" : ", " + more) + "}";
}

std::string seriesItem(const std::string& uid, int number, int instances) {
    std::string s = "{" + attribute("0020000E", "UI", "\"" + uid + "\"") + ", " +
                    attribute("00080060", "CS", "\"CT\"") + ", " +
                    attribute("00200011", "IS", std::to_string(number));
    if (instances >= 0)
        s += ", " + attribute("00201209", "IS", std::to_string(instances));
    return s + "}";
}

// ---------------------------------------------------------------------------------------------

SilentDicomPeer::SilentDicomPeer(std::size_t bytes) : bytes_(bytes) {
    start([this](int fd) {
        open_.push_back(fd);
        ++connections_;
        // The A-ASSOCIATE-RQ (whatever came within a second), then the start of an
        // A-ASSOCIATE-AC: PDU type 2, a body of 200 bytes announced, `bytes_` sent in all.
        char buf[4096];
        if (ready(fd, POLLIN, 1000))
            (void)!::recv(fd, buf, sizeof buf, 0);
        std::string ac = {'\x02', '\x00', '\x00', '\x00', '\x00', '\xc8', '\x00', '\x01'};
        ac.resize(bytes_, '\0');
        (void)!::send(fd, ac.data(), ac.size(), MSG_NOSIGNAL);
        return false;
    });
}

SilentDicomPeer::~SilentDicomPeer() {
    stop();
    for (int fd : open_)
        ::close(fd);
}

StallingDimseProxy::StallingDimseProxy(int target, int pdus, int connection)
    : target_(target), pdus_(pdus), connection_(connection) {
    start([this](int fd) {
        serve(fd, ++connections_ == connection_);
        return true;
    });
}

StallingDimseProxy::~StallingDimseProxy() {
    stop();
}

void LoopbackPeer::relay(int client, int target,
                         const std::function<Relay(const char* bytes, std::size_t n)>& fromServer) {
    const int server = connectLoopback(target);
    if (server < 0)
        return;
    bool stalled = false;
    char buf[65536];
    while (!stopping()) {
        pollfd p[2] = {{client, POLLIN, 0}, {server, short(stalled ? 0 : POLLIN), 0}};
        if (::poll(p, 2, 50) <= 0)
            continue;
        if (p[0].revents) {
            const ssize_t n = ::recv(client, buf, sizeof buf, 0);
            if (n <= 0 || !sendAll(server, buf, std::size_t(n), stopFlag()))
                break;
        }
        if (stalled || !p[1].revents)
            continue;
        const ssize_t n = ::recv(server, buf, sizeof buf, 0);
        if (n <= 0)
            break;
        const Relay next = fromServer(buf, std::size_t(n));
        if (next == Relay::Close)
            break;
        stalled = next == Relay::Stall;
    }
    ::close(server);
}

void StallingDimseProxy::serve(int client, bool stall) {
    // The archive's bytes, PDU by PDU: whole PDUs are passed on; the chosen P-DATA-TF only in
    // part, and then nothing more.
    std::string pending;
    int pdata = 0;
    relay(client, target_, [&](const char* bytes, std::size_t n) {
        pending.append(bytes, n);
        while (pending.size() >= 6) {
            const auto b = [&](int i) {
                return std::size_t(static_cast<unsigned char>(pending[std::size_t(i)]));
            };
            const std::size_t length = (b(2) << 24) | (b(3) << 16) | (b(4) << 8) | b(5);
            if (stall && pending[0] == '\x04' && ++pdata == pdus_) {
                const std::size_t part = 6 + length / 2;
                const std::size_t give = std::min(part, pending.size());
                sendAll(client, pending.data(), give, stopFlag());
                ++stalls_;
                return Relay::Stall;
            }
            if (pending.size() < 6 + length) {
                if (stall && pending[0] == '\x04')
                    --pdata;  // counted again once whole
                break;
            }
            if (!sendAll(client, pending.data(), 6 + length, stopFlag()))
                return Relay::Close;
            pending.erase(0, 6 + length);
        }
        return Relay::Go;
    });
}

}  // namespace clearview::test
