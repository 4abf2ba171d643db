// A loopback HTTP server whose answers a test writes, byte by byte if it likes: the hostile
// DICOMweb service of the archive tests (endless parts, trickles, deep JSON, markup and terminal
// codes in errors, redirects, wrong-typed values, gzip bodies, thousands of studies). Each
// connection is served on a thread of its own, one request, then closed; every request is
// logged. Also a DIMSE peer that accepts an association's connection and goes silent part-way
// through the answer, and the few DICOM JSON pieces the tests build answers from.
#pragma once

#include <atomic>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace clearview::test {

struct HttpRequest {
    std::string method, target;  // "GET", "/dicom-web/studies?limit=101"
    std::string headers;         // the header lines as sent, lower-cased names kept as sent
    std::string body;
    // The value of a header (name in any case); empty when absent.
    std::string header(const std::string& name) const;
};

// A listening socket on a loopback address (127.0.0.1, 127.0.0.2, ...) at a free port, and the
// thread that takes its connections one at a time and hands each to `onConnection`, which
// returns whether the connection is to be closed now (false: it keeps it). The subclass starts
// it once constructed and calls stop() first in its destructor.
class LoopbackPeer {
  public:
    LoopbackPeer(const LoopbackPeer&) = delete;
    LoopbackPeer& operator=(const LoopbackPeer&) = delete;
    int port() const { return port_; }  // 0 when nothing could listen there

  protected:
    explicit LoopbackPeer(const std::string& address = "127.0.0.1");
    ~LoopbackPeer();
    void start(std::function<bool(int fd)> onConnection);
    void stop();
    bool stopping() const { return stop_; }
    const std::atomic<bool>& stopFlag() const { return stop_; }

    // What a proxy does after the server's bytes: go on, stall (read nothing more from the
    // server, both connections kept open) or close.
    enum class Relay { Go, Stall, Close };
    // A proxy's connection: relays between `client` and a new connection to loopback port `target`
    // until a side closes, `fromServer` says Close or the peer stops. The client's bytes go to the
    // server whole; the server's go to `fromServer`, which sends the client what it lets through.
    void relay(int client, int target,
               const std::function<Relay(const char* bytes, std::size_t n)>& fromServer);

  private:
    int listener_ = -1, port_ = 0;
    std::atomic<bool> stop_{false};
    std::thread thread_;
};

// A TCP connection to 127.0.0.1:port; -1 when none could be made.
int connectLoopback(int port);

// The connection, for a handler: what it sends goes out at once.
class Responder {
  public:
    Responder(int fd, const std::atomic<bool>& stopping) : fd_(fd), stopping_(stopping) {}
    // False once the client has gone or the server is stopping.
    bool send(const std::string& bytes);
    // One byte every `seconds`, until done or the client went.
    bool trickle(const std::string& bytes, double seconds);
    // Waits `seconds` (less if the server stops); false when it stops.
    bool pause(double seconds);
    bool stopping() const { return stopping_; }
    std::size_t sent() const { return sent_; }

  private:
    int fd_;
    const std::atomic<bool>& stopping_;
    std::size_t sent_ = 0;
};

class HostileServer : public LoopbackPeer {
  public:
    using Handler = std::function<void(const HttpRequest&, Responder&)>;

    // Listens on `address` (a loopback address: 127.0.0.1, 127.0.0.2, ...) at a free port.
    explicit HostileServer(Handler handler, const std::string& address = "127.0.0.1");
    ~HostileServer();
    // "http://ADDRESS:PORT/dicom-web" (with "USER@" or "USER:PASS@" from `credentials`).
    std::string url(const std::string& credentials = "") const;
    // The request targets so far, in order.
    std::vector<std::string> targets() const;
    std::vector<HttpRequest> requests() const;
    // The most bytes one answer has sent.
    std::size_t mostSent() const { return mostSent_; }

  private:
    void serve(int fd);

    Handler handler_;
    std::string address_;
    mutable std::mutex mutex_;
    std::vector<std::thread> connections_;
    std::vector<HttpRequest> requests_;
    std::atomic<std::size_t> mostSent_{0};
};

// An HTTP/1.1 answer with Content-Length and Connection: close.
std::string httpAnswer(int status, const std::string& reason, const std::string& type,
                       const std::string& body, const std::string& moreHeaders = "");
// The same with Content-Type application/dicom+json.
std::string dicomJsonAnswer(const std::string& json, int status = 200,
                            const std::string& reason = "OK");

// `text` escaped to go between the quotes of a JSON string.
std::string jsonEscaped(const std::string& text);

// DICOM JSON: one attribute {"vr": VR, "Value": [value]} with `value` as JSON text ("\"1.2\"",
// "123", "{\"Alphabetic\": \"DOE^J\"}").
std::string attribute(const std::string& tag, const std::string& vr, const std::string& value);
// A study of a QIDO-RS answer: its UID, patient ID and name, then `more` attributes (JSON,
// comma-separated, may be empty).
std::string studyItem(const std::string& uid, const std::string& patientId = "P1",
                      const std::string& more = "");
// A series of a QIDO-RS answer: its UID, number and instance count (-1: the attribute left out).
std::string seriesItem(const std::string& uid, int number = 1, int instances = 1);

// A TCP peer on 127.0.0.1 that takes a DIMSE association's connection, reads the A-ASSOCIATE-RQ
// and answers with the first `bytes` bytes of an A-ASSOCIATE-AC (header and part of its body),
// then sends nothing more and keeps the connection open: an archive that goes silent
// mid-association.
class SilentDicomPeer : public LoopbackPeer {
  public:
    explicit SilentDicomPeer(std::size_t bytes = 16);
    ~SilentDicomPeer();
    int connections() const { return connections_; }

  private:
    std::size_t bytes_;
    std::vector<int> open_;  // kept open, silent, until the peer goes
    std::atomic<int> connections_{0};
};

// A loopback TCP proxy in front of a DICOM port that passes both directions whole, except on its
// `connection`-th connection (one at a time, from 1): there, the archive's `pdus`-th P-DATA-TF
// PDU goes only as its header and half its body, then nothing more from the archive (what the
// client sends still reaches it): an archive that stops mid-message.
class StallingDimseProxy : public LoopbackPeer {
  public:
    StallingDimseProxy(int target, int pdus, int connection = 1);
    ~StallingDimseProxy();
    int stalls() const { return stalls_; }

  private:
    void serve(int client, bool stall);
    int target_, pdus_, connection_, connections_ = 0;
    std::atomic<int> stalls_{0};
};

}  // namespace clearview::test
