#include "io/net/DicomArchive.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

// clang-format off
#include <dcmtk/config/osconfig.h>  // first of DCMTK's headers
// clang-format on
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmnet/dcmtrans.h>
#include <dcmtk/dcmnet/diutil.h>
#include <dcmtk/dcmnet/scp.h>
#include <dcmtk/dcmnet/scu.h>

#include "core/AtomicFile.h"
#include "core/Error.h"
#include "core/Text.h"
#include "io/DicomText.h"
#include "io/LibraryLogs.h"
#include "io/SeriesSummary.h"

namespace clearview::io::net {

namespace {

// DICOM pads values to an even length with a space (UIDs with a NUL).
constexpr std::string_view kDicomPadding{" \0", 2};

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// What a DCMTK condition means for the user, as the rest of a sentence naming the node. `silent`:
// the node had sent nothing for the timeout when it came (a socket timed out, which DCMTK reports
// as a closed connection).
std::string describe(const OFCondition& c, int timeoutSeconds, bool silent = false) {
    const std::string seconds = std::to_string(timeoutSeconds) + " s";
    // DCMTK wraps the network's condition in DIMSE's ("Failed to receive message", "Read PDV
    // failed", "DUL network closed"): the whole chain is in its text.
    const std::string t = lower(c.text());
    const bool closed = c == DUL_NETWORKCLOSED || t.find("network closed") != std::string::npos;
    if (c == DUL_ASSOCIATIONREJECTED)
        return "refused the association (is its AE title right, and does it know ours?)";
    if (c == DIMSE_NODATAAVAILABLE || c == DUL_READTIMEOUT ||
        (silent && (closed || c == DIMSE_READPDVFAILED || c == DIMSE_RECEIVEFAILED ||
                    c == DIMSE_SENDFAILED || c == DUL_PEERABORTEDASSOCIATION)))
        return "stopped answering (nothing within " + seconds + ")";
    if (c == DUL_PEERABORTEDASSOCIATION)
        return "aborted the association";
    if (closed)
        return "closed the connection";
    if (c == NET_EC_NoAcceptablePresentationContexts)
        return "accepted none of the services we proposed";
    if (t.find("refused") != std::string::npos)
        return "is not listening (connection refused): is the archive running, and the port right?";
    if (t.find("timed out") != std::string::npos || t.find("timeout") != std::string::npos)
        return "did not answer within " + seconds;
    if (t.find("name") != std::string::npos && t.find("resol") != std::string::npos)
        return "cannot be found (unknown host name)";
    return "failed: " + remoteText(c.text());
}

void addSyntaxes(OFList<OFString>& list, std::initializer_list<const char*> uids) {
    for (const char* u : uids)
        list.emplace_back(u);
}

OFList<OFString> uncompressedSyntaxes() {
    OFList<OFString> l;
    addSyntaxes(l,
                {UID_LittleEndianExplicitTransferSyntax, UID_LittleEndianImplicitTransferSyntax});
    return l;
}

// What our storage SCP accepts from the archive: the files as stored, compressed or not.
OFList<OFString> storedSyntaxes() {
    OFList<OFString> l = uncompressedSyntaxes();
    addSyntaxes(l, {UID_JPEGProcess14SV1TransferSyntax, UID_JPEGProcess14TransferSyntax,
                    UID_JPEG2000LosslessOnlyTransferSyntax, UID_JPEG2000TransferSyntax,
                    UID_JPEGLSLosslessTransferSyntax, UID_JPEGLSLossyTransferSyntax,
                    UID_JPEGProcess1TransferSyntax, UID_JPEGProcess2_4TransferSyntax,
                    UID_RLELosslessTransferSyntax, UID_DeflatedExplicitVRLittleEndianTransferSyntax,
                    UID_BigEndianExplicitTransferSyntax});
    return l;
}

bool isPending(Uint16 status) {
    return status == 0xff00 || status == 0xff01;
}

// The instances of one retrieve, written one file each into the folder as they arrive (from the
// C-GET association, or from the C-MOVE storage SCP's thread), each at most maxInstanceBytes and
// together at most maxTransferBytes. An instance of another study or series than the one asked
// for, or past a limit, is refused, and remembered as the problem (a sentence naming the
// archive, or the store; never the staging folder).
class InstanceSink {
  public:
    InstanceSink(std::string folder, std::string studyUid, std::string seriesUid,
                 const AssociationSettings& settings, std::string archive)
        : folder_(std::move(folder)),
          studyUid_(std::move(studyUid)),
          seriesUid_(std::move(seriesUid)),
          archive_(std::move(archive)),
          maxInstance_(settings.maxInstanceBytes),
          maxTransfer_(settings.maxTransferBytes) {}

    // Takes ownership of the dataset. Returns the C-STORE status to answer with.
    Uint16 save(DcmDataset* dataset) {
        std::unique_ptr<DcmFileFormat> file(new DcmFileFormat(dataset, OFFalse));
        DcmDataset* ds = file->getDataset();
        const std::string study = dicomString(ds, DCM_StudyInstanceUID);
        const std::string series = dicomString(ds, DCM_SeriesInstanceUID);
        const std::string sop = dicomString(ds, DCM_SOPInstanceUID);
        std::lock_guard<std::mutex> lock(mutex_);
        const std::string sent = "the archive " + archive_ + " sent an instance";
        if (sop.empty() || study != studyUid_ || (!seriesUid_.empty() && series != seriesUid_))
            return refuse(sent + " of another study or series than the one asked for",
                          STATUS_STORE_Error_DataSetDoesNotMatchSOPClass);
        if (!isDicomUid(sop) || !isDicomUid(series))
            return refuse(sent + " whose SOP Instance or Series Instance UID is no UID",
                          STATUS_STORE_Error_DataSetDoesNotMatchSOPClass);
        const std::string path =
            (fs::path(folder_) / ("i" + std::to_string(files_.size() + 1) + ".dcm")).string();
        const OFCondition c = file->saveFile(path.c_str(), EXS_Unknown);
        bool ok = c.good();
        if (ok)  // on disk before the archive hears it arrived
            ok = syncToDisk(path);
        if (!ok)
            return refuse("the study store cannot take instance " +
                              std::to_string(files_.size() + 1) + " from the archive " + archive_ +
                              " (" + (c.good() ? "fsync failed" : std::string(c.text())) + ")",
                          STATUS_STORE_Refused_OutOfResources);
        std::error_code ec;
        const std::uint64_t size = fs::file_size(path, ec);
        if (size > maxInstance_) {
            fs::remove(path, ec);
            return refuse(sent + " larger than " + std::to_string(maxInstance_ >> 20) +
                              " MB (--max-instance-mb)",
                          STATUS_STORE_Refused_OutOfResources);
        }
        if ((total_ += size) > maxTransfer_) {
            fs::remove(path, ec);
            return refuse("the archive " + archive_ + " sent more than the " +
                              std::to_string(maxTransfer_ >> 20) +
                              " MB a retrieve may bring (--max-transfer-mb)",
                          STATUS_STORE_Refused_OutOfResources);
        }
        files_.push_back(path);
        return STATUS_Success;
    }

    std::vector<std::string> files() const {
        std::lock_guard<std::mutex> lock(mutex_);
        return files_;
    }
    std::string problem() const {
        std::lock_guard<std::mutex> lock(mutex_);
        return problem_;
    }

  private:
    Uint16 refuse(const std::string& problem, Uint16 status) {
        if (problem_.empty())
            problem_ = problem;
        return status;
    }

    mutable std::mutex mutex_;
    std::string folder_, studyUid_, seriesUid_, archive_;
    std::uint64_t maxInstance_, maxTransfer_, total_ = 0;
    std::vector<std::string> files_;
    std::string problem_;
};

// DcmSCU whose C-GET sub-operations go into an InstanceSink, telling `progress` of each instance
// written (C-MOVE: of each pending response, the instances having arrived on our storage SCP)
// with the count the archive's pending responses announce. When `progress` says stop, the
// session ends (C-MOVE: after a C-CANCEL) and `cancelled` is set. A C-FIND stops (a C-CANCEL)
// once it has had one match more than `findLimit` (0: no limit), and sets `more`. `heard` is
// when the archive last sent a message.
class Scu : public DcmSCU {
  public:
    InstanceSink* sink = nullptr;
    const InstanceProgress* progress = nullptr;
    bool cancelled = false;
    int findLimit = 0;
    bool more = false;
    Clock::time_point heard = Clock::now();

    OFCondition handleSTORERequest(const T_ASC_PresentationContextID /*presID*/,
                                   DcmDataset* incoming, OFBool& continueSession,
                                   Uint16& status) override {
        heard = Clock::now();
        if (!incoming || !sink) {
            delete incoming;
            status = STATUS_STORE_Error_CannotUnderstand;
            return EC_Normal;
        }
        status = sink->save(incoming);
        if (status == STATUS_Success && !tell())
            continueSession = OFFalse;
        return EC_Normal;
    }
    OFCondition handleCGETResponse(const T_ASC_PresentationContextID presID,
                                   RetrieveResponse* response, OFBool& continueSession) override {
        heard = Clock::now();
        count(response);
        const OFCondition c = DcmSCU::handleCGETResponse(presID, response, continueSession);
        if (cancelled)
            continueSession = OFFalse;
        return c;
    }
    OFCondition handleMOVEResponse(const T_ASC_PresentationContextID presID,
                                   RetrieveResponse* response, OFBool& waitForNext) override {
        heard = Clock::now();
        count(response);
        const OFCondition c = DcmSCU::handleMOVEResponse(presID, response, waitForNext);
        if (!waitForNext) {  // the last answer: what arrived, nothing left to cancel
            if (progress && *progress && sink && !cancelled)
                (*progress)(int(sink->files().size()), expected_);
        } else if (!tell()) {
            sendCANCELRequest(presID);
            waitForNext = OFFalse;
        }
        return c;
    }
    OFCondition handleFINDResponse(const T_ASC_PresentationContextID presID, QRResponse* response,
                                   OFBool& waitForNext) override {
        heard = Clock::now();
        const OFCondition c = DcmSCU::handleFINDResponse(presID, response, waitForNext);
        if (findLimit > 0 && response && isPending(response->m_status) && ++found_ > findLimit) {
            more = true;
            sendCANCELRequest(presID);
            waitForNext = OFFalse;
        }
        return c;
    }

  private:
    int expected_ = 0, found_ = 0;
    void count(const RetrieveResponse* r) {
        if (!r)
            return;
        const int n = int(r->m_numberOfRemainingSubops + r->m_numberOfCompletedSubops +
                          r->m_numberOfFailedSubops + r->m_numberOfWarningSubops);
        if (isPending(r->m_status) || n > 0)
            expected_ = n;
    }
    // False when the user cancelled.
    bool tell() {
        if (!cancelled && progress && *progress && sink &&
            !(*progress)(int(sink->files().size()), expected_))
            cancelled = true;
        return !cancelled;
    }
};

// Our storage SCP for C-MOVE: accepts the archive's associations on the move port and writes
// what it sends into the sink, until stop() (checked every second between associations).
class MoveReceiver : public DcmSCP {
  public:
    explicit MoveReceiver(InstanceSink& sink) : sink_(sink) {}

    void stop() { stop_ = true; }

  protected:
    OFCondition handleIncomingCommand(T_DIMSE_Message* message,
                                      const DcmPresentationContextInfo& info) override {
        if (stop_)  // a retrieve cancelled or failed: the archive's association is aborted
            return DIMSE_ILLEGALASSOCIATION;
        if (message->CommandField != DIMSE_C_STORE_RQ)
            return DcmSCP::handleIncomingCommand(message, info);
        T_DIMSE_C_StoreRQ& request = message->msg.CStoreRQ;
        DcmDataset* dataset = nullptr;
        OFCondition c = receiveSTORERequest(request, info.presentationContextID, dataset);
        if (c.bad()) {
            delete dataset;
            return c;
        }
        const Uint16 status = sink_.save(dataset);
        return sendSTOREResponse(info.presentationContextID, request, status);
    }
    OFBool stopAfterConnectionTimeout() override { return stop_.load(); }
    OFBool stopAfterCurrentAssociation() override { return stop_.load(); }

  private:
    InstanceSink& sink_;
    std::atomic<bool> stop_{false};
};

// Every wait of DCMTK's from the timeout: the connection, the association's negotiation (ACSE),
// each DIMSE message, and the sockets themselves (DCMTK's process-wide default of 60 s would
// otherwise win over a peer that stops mid-message).
void useTimeout(int seconds) {
    dcmSocketReceiveTimeout.set(Sint32(seconds));
    dcmSocketSendTimeout.set(Sint32(seconds));
}

// One association with the archive for the duration of a request; released (or, after a
// failure, aborted) when it goes.
class Association {
  public:
    Association(const DicomNode& node, const AssociationSettings& settings)
        : node_(node), settings_(settings) {
        quietDcmtk();
        // A peer that closes the socket while we write must give an error, not end the program.
        std::signal(SIGPIPE, SIG_IGN);
        const Uint32 t = Uint32(settings.timeoutSeconds);
        useTimeout(settings.timeoutSeconds);
        scu.setAETitle(settings.ourAet.c_str());
        scu.setPeerAETitle(node.aet.c_str());
        scu.setPeerHostName(node.host.c_str());
        scu.setPeerPort(Uint16(node.port));
        scu.setConnectionTimeout(Sint32(t));
        scu.setACSETimeout(t);
        scu.setDIMSEBlockingMode(DIMSE_NONBLOCKING);
        scu.setDIMSETimeout(t);
    }
    Association(const Association&) = delete;
    Association& operator=(const Association&) = delete;
    ~Association() {
        if (scu.isConnected())
            scu.abortAssociation();
    }

    void open() {
        scu.heard = Clock::now();
        OFCondition c = scu.initNetwork();
        if (c.good())
            c = scu.negotiateAssociation();
        if (c.bad())
            throw InputError("the archive " + node_.label() + " " +
                             describe(c, settings_.timeoutSeconds, silent()));
        scu.heard = Clock::now();
    }
    void release() {
        if (scu.isConnected())
            scu.releaseAssociation();
    }
    // The accepted presentation context of `sopClass`, or an InputError saying what `what` is.
    T_ASC_PresentationContextID context(const char* sopClass, const std::string& what) {
        const T_ASC_PresentationContextID id = scu.findAnyPresentationContextID(sopClass, "");
        if (id == 0)
            throw InputError("the archive " + node_.label() + " does not offer " + what);
        return id;
    }
    // After a network failure: the connection goes without an A-ABORT, whose delivery to a peer
    // that stopped answering DCMTK would wait for.
    void drop() {
        if (scu.isConnected())
            scu.closeAssociation(DCMSCU_PEER_ABORTED_ASSOCIATION);
    }
    // Whether the archive has sent nothing for (most of) the timeout.
    bool silent() const {
        return Clock::now() - scu.heard >=
               std::chrono::milliseconds(750 * std::int64_t(settings_.timeoutSeconds));
    }
    [[noreturn]] void fail(const std::string& during, const OFCondition& c) {
        const bool quiet = silent();
        drop();
        throw InputError("the archive " + node_.label() + " " +
                         describe(c, settings_.timeoutSeconds, quiet) + " during " + during);
    }

    Scu scu;

  private:
    DicomNode node_;
    AssociationSettings settings_;
};

template <class T>
struct OwnedList {
    OFList<T*> items;
    ~OwnedList() {
        for (T* p : items)
            delete p;
    }
};

// Query keys of the study level: keyword -> tag, and how the value is checked.
const std::vector<std::pair<std::string, DcmTagKey>>& studyKeys() {
    static const std::vector<std::pair<std::string, DcmTagKey>> keys = {
        {"PatientID", DCM_PatientID},
        {"PatientName", DCM_PatientName},
        {"StudyDate", DCM_StudyDate},
        {"AccessionNumber", DCM_AccessionNumber},
        {"ModalitiesInStudy", DCM_ModalitiesInStudy},
        {"StudyInstanceUID", DCM_StudyInstanceUID}};
    return keys;
}

std::vector<std::string> splitBackslash(const std::string& s) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (start <= s.size() && !s.empty()) {
        const auto end = s.find('\\', start);
        out.push_back(s.substr(start, end == std::string::npos ? std::string::npos : end - start));
        if (end == std::string::npos)
            break;
        start = end + 1;
    }
    return out;
}

// The values of one C-FIND match, checked as DicomWebArchive checks DICOM JSON: UIDs against the
// UID syntax, text values at most 1 KB and without control characters, numbers whole. A value
// that is not so is refused, naming the match (`where`) and the attribute.
class Match {
  public:
    Match(DcmDataset* ds, std::string where) : ds_(ds), where_(std::move(where)) {
        // The archive's character set to UTF-8, where DCMTK can (else the bytes as they are,
        // what is not UTF-8 shown as U+FFFD).
        if (ds_ && ds_->tagExistsWithValue(DCM_SpecificCharacterSet))
            ds_->convertToUTF8();
    }
    std::string uid(const DcmTagKey& tag, const char* name) const {
        std::string v = trim(dicomString(ds_, tag), kDicomPadding);
        if (!v.empty() && !isDicomUid(v))
            bad(name, "is \"" + remoteText(v, 80) + "\", not a UID");
        return v;
    }
    std::string text(const DcmTagKey& tag, const char* name) const {
        const std::string v = dicomString(ds_, tag);
        if (v.size() > 1024)
            bad(name, "is " + std::to_string(v.size()) + " bytes long (at most 1024)");
        return remoteValue(trim(v, kDicomPadding));
    }
    std::optional<int> number(const DcmTagKey& tag, const char* name) const {
        const std::string v = trim(dicomString(ds_, tag), kDicomPadding);
        if (v.empty())
            return std::nullopt;
        if (v.size() > 9 || v.find_first_not_of("0123456789") != std::string::npos)
            bad(name, "is \"" + remoteText(v, 40) + "\", not a whole number");
        return int(std::strtol(v.c_str(), nullptr, 10));
    }
    // A Series Number: none when absent or empty, else a DICOM IS (io/SeriesSummary.h).
    std::optional<int> seriesNumber(const DcmTagKey& tag, const char* name) const {
        const std::string v = trim(dicomString(ds_, tag), kDicomPadding);
        if (v.empty())
            return std::nullopt;
        const std::optional<int> n = parseSeriesNumber(v);
        if (!n)
            bad(name, "is \"" + remoteText(v, 40) +
                          "\", not a whole number from -2147483648 to 2147483647");
        return n;
    }

  private:
    [[noreturn]] void bad(const char* name, const std::string& problem) const {
        throw InputError(where_ + " whose " + name + " " + problem);
    }
    DcmDataset* ds_;
    std::string where_;
};

// The matches of one C-FIND (Study Root) over the open association, their data sets owned by
// `responses`: each pending answer's, once the archive's last status says it finished (or, with
// `limited`, that it stopped at our C-CANCEL after the limit). `what` names the search.
std::vector<DcmDataset*> findMatches(Association& a, DcmDataset& query, const std::string& what,
                                     const std::string& label, bool limited,
                                     OwnedList<QRResponse>& responses) {
    a.scu.heard = Clock::now();
    const OFCondition c = a.scu.sendFINDRequest(
        a.context(UID_FINDStudyRootQueryRetrieveInformationModel, "searches (C-FIND)"), &query,
        &responses.items);
    if (c.bad())
        a.fail(what, c);
    std::vector<DcmDataset*> matches;
    for (QRResponse* r : responses.items) {
        const bool cancelled =
            limited && r->m_status == STATUS_FIND_Cancel_MatchingTerminatedDueToCancelRequest;
        if (!isPending(r->m_status) && r->m_status != STATUS_Success && !cancelled)
            throw InputError("the archive " + label + " refused " + what + ": " +
                             DU_cfindStatusString(r->m_status));
        if (r->m_dataset && isPending(r->m_status))
            matches.push_back(r->m_dataset);
    }
    return matches;
}

// The series of one study over an open association (a Study Root C-FIND context accepted),
// by Series Number.
std::vector<SeriesInfo> seriesOn(Association& a, const std::string& label,
                                 const std::string& studyUid) {
    if (!isDicomUid(studyUid))
        throw InputError("the archive " + label + ": \"" + remoteText(studyUid, 80) +
                         "\" is no Study Instance UID to search the series of");
    DcmDataset query;
    query.putAndInsertOFStringArray(DCM_QueryRetrieveLevel, "SERIES");
    query.putAndInsertOFStringArray(DCM_StudyInstanceUID, studyUid.c_str());
    for (const DcmTagKey& tag : {DCM_SeriesInstanceUID, DCM_Modality, DCM_SeriesDescription,
                                 DCM_SeriesNumber, DCM_NumberOfSeriesRelatedInstances})
        query.putAndInsertOFStringArray(tag, "");
    OwnedList<QRResponse> responses;
    const std::string what = "the series search (C-FIND) of study " + studyUid;
    std::vector<SeriesInfo> series;
    int n = 0;
    for (DcmDataset* match : findMatches(a, query, what, label, false, responses)) {
        const Match m(match, "the archive " + label + " answered " + what + " with series " +
                                 std::to_string(++n));
        SeriesInfo s;
        s.seriesUid = m.uid(DCM_SeriesInstanceUID, "Series Instance UID");
        s.modality = m.text(DCM_Modality, "Modality");
        s.description = m.text(DCM_SeriesDescription, "Series Description");
        s.number = m.seriesNumber(DCM_SeriesNumber, "Series Number");
        s.instances =
            m.number(DCM_NumberOfSeriesRelatedInstances, "Number of Series Related Instances")
                .value_or(0);
        if (!s.seriesUid.empty())
            series.push_back(std::move(s));
    }
    sortBySeriesNumber(series);
    return series;
}

}  // namespace

DicomArchive::DicomArchive(DicomNode node, AssociationSettings settings)
    : node_(std::move(node)), settings_(std::move(settings)) {}

void DicomArchive::echo() const {
    Association a(node_, settings_);
    a.scu.addPresentationContext(UID_VerificationSOPClass, uncompressedSyntaxes());
    a.open();
    const OFCondition c =
        a.scu.sendECHORequest(a.context(UID_VerificationSOPClass, "verification (C-ECHO)"));
    if (c.bad())
        a.fail("C-ECHO", c);
    a.release();
}

FindResult DicomArchive::findStudies(const FindKeys& keys, int limit) const {
    limit = std::max(limit, 1);
    DcmDataset query;
    query.putAndInsertOFStringArray(DCM_QueryRetrieveLevel, "STUDY");
    for (const auto& [name, tag] : studyKeys())
        query.putAndInsertOFStringArray(tag, "");
    for (const DcmTagKey& tag : {DCM_StudyDescription, DCM_StudyTime})
        query.putAndInsertOFStringArray(tag, "");
    for (const auto& [key, value] : keys) {
        checkFindKey(key, value);
        for (const auto& [name, tag] : studyKeys())
            if (name == key)
                query.putAndInsertOFStringArray(tag, value.c_str());
    }
    const std::string label = node_.label();
    FindResult found;
    {
        Association a(node_, settings_);
        a.scu.addPresentationContext(UID_FINDStudyRootQueryRetrieveInformationModel,
                                     uncompressedSyntaxes());
        a.scu.findLimit = limit;
        a.open();
        OwnedList<QRResponse> responses;
        int n = 0;
        for (DcmDataset* match :
             findMatches(a, query, "the study search (C-FIND)", label, true, responses)) {
            if (n == limit)
                break;
            const Match m(match, "the archive " + label +
                                     " answered the study search (C-FIND) with study " +
                                     std::to_string(++n));
            StudyInfo s;
            s.studyUid = m.uid(DCM_StudyInstanceUID, "Study Instance UID");
            s.patientId = m.text(DCM_PatientID, "Patient ID");
            s.patientName = m.text(DCM_PatientName, "Patient's Name");
            s.studyDate = m.text(DCM_StudyDate, "Study Date");
            s.accession = m.text(DCM_AccessionNumber, "Accession Number");
            s.description = m.text(DCM_StudyDescription, "Study Description");
            for (const std::string& x :
                 splitBackslash(m.text(DCM_ModalitiesInStudy, "Modalities in Study")))
                if (!trim(x, kDicomPadding).empty())
                    s.modalities.push_back(trim(x, kDicomPadding));
            if (!s.studyUid.empty())
                found.studies.push_back(std::move(s));
        }
        found.more = a.scu.more;
        if (a.scu.more)  // cancelled: the archive's last answer is not waited for
            a.drop();
        else
            a.release();
    }
    // The series searches on one association, together within the timeout; a failing one is
    // its study's problem (a broken association is opened again for the next).
    const auto deadline = Clock::now() + std::chrono::seconds(settings_.timeoutSeconds);
    std::unique_ptr<Association> a;
    for (StudyInfo& s : found.studies) {
        const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
        if (left <= 0) {
            s.seriesProblem =
                "its series were not searched: the find's series searches took "
                "their " +
                std::to_string(settings_.timeoutSeconds) + " s (--timeout)";
            continue;
        }
        AssociationSettings now = settings_;
        now.timeoutSeconds = std::max(1, int(std::ceil(left)));
        try {
            if (!a || !a->scu.isConnected()) {
                a = std::make_unique<Association>(node_, now);
                a->scu.addPresentationContext(UID_FINDStudyRootQueryRetrieveInformationModel,
                                              uncompressedSyntaxes());
                a->open();
            } else {
                a->scu.setDIMSETimeout(Uint32(now.timeoutSeconds));
            }
            s.series = seriesOn(*a, label, s.studyUid);
        } catch (const InputError& e) {
            s.seriesProblem = e.what();
        }
    }
    if (a)
        a->release();
    return found;
}

std::vector<SeriesInfo> DicomArchive::findSeries(const std::string& studyUid) const {
    Association a(node_, settings_);
    a.scu.addPresentationContext(UID_FINDStudyRootQueryRetrieveInformationModel,
                                 uncompressedSyntaxes());
    a.open();
    std::vector<SeriesInfo> series = seriesOn(a, node_.label(), studyUid);
    a.release();
    return series;
}

Retrieved DicomArchive::retrieve(const std::string& studyUid, const std::string& seriesUid,
                                 const std::string& folder,
                                 const InstanceProgress& progress) const {
    const bool move = settings_.movePort > 0;
    const char* model = move ? UID_MOVEStudyRootQueryRetrieveInformationModel
                             : UID_GETStudyRootQueryRetrieveInformationModel;
    const std::string method = move ? "C-MOVE" : "C-GET";
    const std::string prefix = "the archive " + node_.label() + " ";
    for (const std::string* uid : {&studyUid, &seriesUid})
        if ((uid == &studyUid || !uid->empty()) && !isDicomUid(*uid))
            throw InputError(prefix + "cannot be asked for \"" + remoteText(*uid, 80) +
                             "\": it is no DICOM UID");
    const std::string what = seriesUid.empty() ? "study " + studyUid : "series " + seriesUid;
    DcmDataset query;
    query.putAndInsertOFStringArray(DCM_QueryRetrieveLevel, seriesUid.empty() ? "STUDY" : "SERIES");
    query.putAndInsertOFStringArray(DCM_StudyInstanceUID, studyUid.c_str());
    if (!seriesUid.empty())
        query.putAndInsertOFStringArray(DCM_SeriesInstanceUID, seriesUid.c_str());

    InstanceSink sink(folder, studyUid, seriesUid, settings_, node_.label());
    const auto start = std::chrono::steady_clock::now();
    Association a(node_, settings_);
    a.scu.sink = &sink;
    a.scu.progress = &progress;
    a.scu.addPresentationContext(model, uncompressedSyntaxes());
    if (!move)  // the archive sends the instances back on this association, as our SCP role
        for (int i = 0; i < numberOfDcmLongSCUStorageSOPClassUIDs; ++i)
            a.scu.addPresentationContext(dcmLongSCUStorageSOPClassUIDs[i], uncompressedSyntaxes(),
                                         ASC_SC_ROLE_SCP);

    std::unique_ptr<MoveReceiver> receiver;
    std::thread listener;
    auto stopListening = [&] {
        if (receiver)
            receiver->stop();
        if (listener.joinable())
            listener.join();
    };
    if (move) {
        receiver = std::make_unique<MoveReceiver>(sink);
        receiver->setPort(Uint16(settings_.movePort));
        receiver->setAETitle(settings_.ourAet.c_str());
        receiver->setConnectionBlockingMode(DUL_NOBLOCK);
        receiver->setConnectionTimeout(1);
        receiver->setDIMSEBlockingMode(DIMSE_NONBLOCKING);
        receiver->setDIMSETimeout(Uint32(settings_.timeoutSeconds));
        // Also how long DCMTK waits, after an A-ABORT of ours, for an archive that stopped
        // answering to close the connection: short, so that a C-MOVE cut off part-way ends
        // soon after the timeout.
        receiver->setACSETimeout(Uint32(std::min(settings_.timeoutSeconds, 2)));
        receiver->setHostLookupEnabled(OFFalse);
        OFList<OFString> stored = storedSyntaxes();
        receiver->addPresentationContext(UID_VerificationSOPClass, uncompressedSyntaxes());
        for (int i = 0; i < numberOfDcmLongSCUStorageSOPClassUIDs; ++i)
            receiver->addPresentationContext(dcmLongSCUStorageSOPClassUIDs[i], stored);
        const OFCondition c = receiver->openListenPort();
        if (c.bad())
            throw InputError("cannot listen on port " + std::to_string(settings_.movePort) +
                             " for the C-MOVE from " + node_.label() + " (" + c.text() +
                             "): is another program using it?");
        listener = std::thread([&receiver] { receiver->acceptAssociations(); });
    }
    OwnedList<RetrieveResponse> responses;
    OFCondition c;
    try {
        a.open();
        const T_ASC_PresentationContextID id =
            a.context(model, move ? "retrieval by C-MOVE" : "retrieval by C-GET");
        a.scu.heard = Clock::now();
        c = move ? a.scu.sendMOVERequest(id, settings_.ourAet.c_str(), &query, &responses.items)
                 : a.scu.sendCGETRequest(id, &query, &responses.items);
    } catch (...) {
        stopListening();
        throw;
    }
    // The retrieve's time ends with the archive's last answer, before our SCP's shutdown.
    const auto done = std::chrono::steady_clock::now();
    if (a.scu.cancelled) {  // the archive stops on the abort; our SCP's association ends with it
        a.scu.abortAssociation();
        stopListening();
        throw Cancelled();
    }
    const bool silent = a.silent();
    stopListening();
    const std::vector<std::string> files = sink.files();
    const std::string sofar =
        " (" + std::to_string(files.size()) + " instances had arrived; none was kept)";
    if (!sink.problem().empty()) {
        a.drop();
        throw InputError(sink.problem() + " during the " + method + " of " + what + sofar);
    }
    // What an archive that does not know our AE title as a C-MOVE destination does (Orthanc
    // aborts, others answer "Move Destination unknown"), said with what to configure there.
    const std::string destination =
        "; does the archive know our AE title " + settings_.ourAet +
        " as a C-MOVE destination? It must be configured there with this host and port " +
        std::to_string(settings_.movePort);
    if (c.bad()) {
        a.drop();
        throw InputError(
            prefix + describe(c, settings_.timeoutSeconds, silent) + " during the " + method +
            " of " + what + sofar +
            (move && files.empty() && c == DUL_PEERABORTEDASSOCIATION ? destination : ""));
    }
    // DCMTK ends a C-GET whose instance stopped arriving part-way without an error: no final
    // answer came, and the archive had been silent for the timeout.
    if (responses.items.empty() || isPending(responses.items.back()->m_status)) {
        a.drop();
        throw InputError(prefix +
                         (silent ? "stopped answering (nothing within " +
                                       std::to_string(settings_.timeoutSeconds) + " s)"
                                 : std::string("ended")) +
                         " during the " + method + " of " + what +
                         (silent ? "" : " without its final answer") + sofar);
    }
    const RetrieveResponse* last = responses.items.back();
    if (last->m_status != STATUS_Success) {
        std::string detail =
            move ? DU_cmoveStatusString(last->m_status) : DU_cgetStatusString(last->m_status);
        if (last->m_numberOfFailedSubops > 0)
            detail += ", " + std::to_string(last->m_numberOfFailedSubops) + " instances failed";
        if (move && (last->m_numberOfFailedSubops > 0 || files.empty()))
            detail += destination;
        throw InputError(prefix + "could not complete the " + method + " of " + what + " (" +
                         detail + ")" + sofar);
    }
    if (files.empty())
        throw InputError(prefix + "holds no " + what);
    if (last->m_numberOfCompletedSubops != 0 && files.size() != last->m_numberOfCompletedSubops)
        throw InputError(prefix + "announced " + std::to_string(last->m_numberOfCompletedSubops) +
                         " instances of " + what + " but " + std::to_string(files.size()) +
                         " arrived" + sofar);
    a.release();
    Retrieved r;
    r.files = files;
    r.seconds = std::chrono::duration<double>(done - start).count();
    r.method = method;
    return r;
}

std::string DicomArchive::store(const std::string& file) const {
    quietDcmtk();
    DcmFileFormat ff;
    if (ff.loadFile(file.c_str()).bad())
        throw InputError(file + ": not a DICOM file that can be sent");
    DcmDataset* ds = ff.getDataset();
    const std::string sopClass = dicomString(ds, DCM_SOPClassUID);
    std::string sop = dicomString(ds, DCM_SOPInstanceUID);
    if (sopClass.empty() || sop.empty())
        throw InputError(file + ": has no SOP Class or SOP Instance UID to send it with");
    OFList<OFString> syntaxes;
    const DcmXfer xfer(ds->getOriginalXfer());
    if (xfer.getXfer() != EXS_Unknown)
        syntaxes.emplace_back(xfer.getXferID());
    for (const OFString& s : uncompressedSyntaxes())
        if (std::find(syntaxes.begin(), syntaxes.end(), s) == syntaxes.end())
            syntaxes.push_back(s);
    Association a(node_, settings_);
    a.scu.addPresentationContext(sopClass.c_str(), syntaxes);
    a.open();
    const T_ASC_PresentationContextID id = a.context(sopClass.c_str(), "storage of " + file);
    Uint16 status = 0;
    const OFCondition c = a.scu.sendSTORERequest(id, OFFilename(), ds, status);
    if (c.bad())
        a.fail("the C-STORE of " + file, c);
    if (status != STATUS_Success && (status & 0xf000) != 0xb000)
        throw InputError("the archive " + node_.label() + " refused to store " + file + " (" +
                         DU_cstoreStatusString(status) + ")");
    a.release();
    return sop;
}

}  // namespace clearview::io::net
