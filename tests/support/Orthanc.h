// Debian's Orthanc as the archive of a test (docs/TESTING.md, Servers): started on free loopback
// ports (DICOM and HTTP) with a configuration written at test time (its own storage and index under
// the folder given, its own AE title, our AE title listed with a C-MOVE port), with the DICOMweb
// plugin enabled at /dicom-web/. Stopped when it goes, and dying with the test process if that dies
// first. Also the loopback HTTP client the tests talk to its REST API with.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <string>

namespace clearview::test {

// A TCP port on 127.0.0.1 that nothing listens on now (0 if none could be had).
int freePort();

struct HttpReply {
    int status = 0;  // 0: no connection or no HTTP answer
    std::string body;
};

// One HTTP/1.0 request to 127.0.0.1:port (the server closes the connection after the reply).
HttpReply http(int port, const std::string& method, const std::string& path,
               const std::string& body = "", const std::string& type = "application/json");

// The whole file (empty when it cannot be read).
std::string slurp(const std::string& path);

class Orthanc {
  public:
    static constexpr const char* kExecutable = "/usr/sbin/Orthanc";
    static constexpr const char* kDicomWebPlugin =
        "/usr/share/orthanc/plugins/libOrthancDicomWeb.so";

    // Writes the configuration into `dir` (created) and starts Orthanc; afterwards
    // skipReason() or problem() say whether it runs.
    explicit Orthanc(std::string dir, std::string aet = "CVTESTPACS",
                     std::string ourAet = "CLEARVIEW");
    ~Orthanc();
    Orthanc(const Orthanc&) = delete;
    Orthanc& operator=(const Orthanc&) = delete;

    // Non-empty when Orthanc or its DICOMweb plugin is not installed: the test is skipped.
    const std::string& skipReason() const { return skipReason_; }
    // Non-empty when it is installed but did not start (with its log).
    const std::string& problem() const { return problem_; }
    bool running() const { return pid_ > 0; }

    // Starts it again on the same ports and storage after stop(); true once it answers.
    bool start();
    // SIGTERM, then SIGKILL if it has not gone within 10 s.
    void stop();
    // SIGSTOP / SIGCONT: an archive that stops answering mid-request.
    void pause();
    void resume();
    pid_t pid() const { return pid_; }

    int dicomPort() const { return dicomPort_; }
    int httpPort() const { return httpPort_; }
    int movePort() const { return movePort_; }  // where Orthanc sends our C-MOVEs
    const std::string& aet() const { return aet_; }
    std::string dicomNode() const;    // "AET@127.0.0.1:PORT"
    std::string dicomWebUrl() const;  // "http://127.0.0.1:PORT/dicom-web"

    // POST /instances of the file. Returns Orthanc's ID of the instance's study; throws
    // std::runtime_error when Orthanc refuses it.
    std::string upload(const std::string& file) const;
    // How many instances Orthanc holds of the study with that Study Instance UID (REST).
    std::size_t instancesOfStudy(const std::string& studyUid) const;
    // Orthanc's ID of the study with that Study Instance UID, empty when it has none.
    std::string studyId(const std::string& studyUid) const;

  private:
    std::string dir_, aet_, ourAet_;
    int dicomPort_ = 0, httpPort_ = 0, movePort_ = 0;
    pid_t pid_ = -1;
    std::string skipReason_, problem_;
};

}  // namespace clearview::test
