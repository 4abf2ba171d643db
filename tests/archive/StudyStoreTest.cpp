// The local study store without an archive: imports checked whole before anything moves (cut,
// garbled and mis-sized instances of every compression refused, naming the source and the UID),
// the index naming only files that are there and unchanged, abandoned imports cleared, folders
// imported (the user's folder unchanged, a cancelled or killed import leaving the index clean),
// UID clashes across studies refused naming both, nothing written outside the store through a
// planted symbolic link, a damaged index named with the command that remakes it, --store-check's
// and --store-rebuild's library side; and the AET@HOST:PORT parser.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcpixseq.h>
#include <dcmtk/dcmdata/dcpxitem.h>
#include <dcmtk/dcmdata/dctk.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "core/Error.h"
#include "io/DicomProbe.h"
#include "io/DicomVerify.h"
#include "io/net/DicomArchive.h"
#include "io/net/DicomNode.h"
#include "io/net/StudyStore.h"
#include "support/Files.h"
#include "support/HostileDicom.h"
#include "support/ImageCompare.h"
#include "support/StoreIndex.h"

namespace clearview::test {
namespace {

namespace fs = std::filesystem;

// The Philips phantom's study and series (../shared/data/ct/philips-phantom-5mm).
constexpr const char* kStudy = "1.3.46.670589.33.1.27492712521914879309.27169771283235650014";
constexpr const char* kSeries = "1.3.46.670589.33.1.6002432791750815306.26862469513794233732";
constexpr const char* kSource = "the archive TEST@127.0.0.1:1";

// What `f` says, or the exception's message it threw.
template <class F>
std::string messageOf(F&& f) {
    try {
        f();
    } catch (const std::exception& e) {
        return e.what();
    }
    return "(no exception)";
}

bool contains(const std::string& s, const std::string& part) {
    return s.find(part) != std::string::npos;
}

// The last fragment of compressed pixel data (where a code stream ends) edited, its DICOM lengths
// made to fit; or, with `drop`, removed.
void editFragment(DcmDataset& ds, const std::function<void(std::vector<Uint8>&)>& edit,
                  bool drop = false) {
    DcmElement* e = nullptr;
    ASSERT_TRUE(ds.findAndGetElement(DCM_PixelData, e).good());
    auto* pd = static_cast<DcmPixelData*>(e);
    E_TransferSyntax xfer = EXS_Unknown;
    const DcmRepresentationParameter* param = nullptr;
    pd->getOriginalRepresentationKey(xfer, param);
    DcmPixelSequence* seq = nullptr;
    ASSERT_TRUE(pd->getEncapsulatedRepresentation(xfer, param, seq).good());
    if (drop) {
        DcmPixelItem* last = nullptr;
        ASSERT_TRUE(seq->remove(last, seq->card() - 1).good());
        delete last;
        return;
    }
    DcmPixelItem* item = nullptr;
    ASSERT_TRUE(seq->getItem(item, seq->card() - 1).good());
    Uint8* data = nullptr;
    item->getUint8Array(data);
    std::vector<Uint8> bytes(data, data + item->getLength());
    edit(bytes);
    if (bytes.size() % 2)
        bytes.push_back(0);
    item->putUint8Array(bytes.data(), Uint32(bytes.size()));
}

io::InstanceHeader headerOf(const fs::path& file) {
    return io::readInstanceHeader(file.string());
}

// --- io/DicomVerify.h -------------------------------------------------------------------------

// Every instance of the shared data passes, whatever its compression (JPEG, JPEG-LS, RLE, JPEG
// 2000, multi-frame, 1-bit segmentations, big-endian, deflated).
TEST(DicomVerify, EveryWholeSharedInstancePasses) {
    REQUIRE_SHARED_DATA();
    int checked = 0;
    std::vector<std::string> refused;
    for (const auto& f : fs::recursive_directory_iterator(sharedData(""))) {
        if (!f.is_regular_file() || !io::probeDicomFile(f.path().string()).ok())
            continue;
        const std::string m = messageOf([&] {
            io::verifyDicomInstance(f.path().string(),
                                    [&](const io::InstanceHeader&) { return f.path().string(); });
        });
        ++checked;
        if (m != "(no exception)")
            refused.push_back(m);
    }
    EXPECT_GT(checked, 150);
    EXPECT_TRUE(refused.empty()) << refused.size() << " refused, the first: " << refused.front();
    // What verifying costs a retrieve, per instance: native slices are read, JPEG 2000 decoded.
    for (const char* series : {"ct/philips-phantom-5mm", "ct/totalseg-abdomen-j2k"}) {
        const std::vector<fs::path> files = dicom::slicesOf(sharedData(series));
        const auto start = std::chrono::steady_clock::now();
        for (const fs::path& f : files)
            if (f.filename() != "DIRFILE")
                io::verifyDicomInstance(f.string(), [](const io::InstanceHeader&) { return ""; });
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count();
        std::printf("verified %s: %.1f ms an instance\n", series, ms / double(files.size()));
    }
}

struct Damage {
    std::string name, shared;
    std::function<void(const fs::path&)> apply;
    std::vector<std::string> words;  // each in the refusal
};

// Damage wherever it lies is refused, named by the caller's name and with what is wrong: a file
// cut short anywhere (also exactly before its pixel data), a header that claims more pixels than
// it holds, code streams cut or garbled with their DICOM lengths made to fit, a frame missing.
TEST(DicomVerify, DamageIsFoundWhereverItLies) {
    REQUIRE_SHARED_DATA();
    const fs::path dir = fs::path(outputDir()) / "verify-damage";
    fs::remove_all(dir);
    fs::create_directories(dir);
    using dicom::modify;
    auto cutTo = [](double fraction) {
        return [fraction](const fs::path& f) {
            fs::resize_file(f, std::uintmax_t(double(fs::file_size(f)) * fraction));
        };
    };
    auto cutStream = [](double fraction) {
        return [fraction](const fs::path& f) {
            modify(f, [&](DcmDataset& ds) {
                editFragment(ds, [&](std::vector<Uint8>& b) {
                    b.resize(std::size_t(double(b.size()) * fraction));
                });
            });
        };
    };
    // Its markers garbled (garbage inside JPEG 2000's coded data decodes, as noise: no decoder
    // can tell it, and no DICOM checksum exists).
    auto garbleStream = [](const fs::path& f) {
        modify(f, [&](DcmDataset& ds) {
            editFragment(ds, [&](std::vector<Uint8>& b) {
                std::mt19937 random(3);
                for (std::size_t i = 100; i < 400; ++i)
                    b[i] = Uint8(random());
            });
        });
    };
    const std::string phantom = "ct/philips-phantom-5mm";
    const std::vector<Damage> damages = {
        {"cut in its pixels", phantom, cutTo(0.6), {"damaged DICOM file", "cut short"}},
        {"cut in its header", phantom, cutTo(0.01), {"damaged DICOM file"}},
        {"cut before its pixels",
         phantom,
         [](const fs::path& f) {
             const std::string bytes = readBytes(f);
             const std::size_t at = bytes.rfind(std::string("\xE0\x7F\x10\x00", 4));
             ASSERT_NE(at, std::string::npos);
             fs::resize_file(f, at);
         },
         {"without pixel data"}},
        {"more rows than pixels",
         phantom,
         [](const fs::path& f) {
             modify(f, [](DcmDataset& ds) { ds.putAndInsertUint16(DCM_Rows, 600); });
         },
         {"pixel data holds 524288 bytes", "512x600 pixels", "need 614400"}},
        {"garbage", phantom, garbleFile, {"not DICOM"}},
        {"J2K cut", "syntax/693_J2KR.dcm", cutStream(0.5), {"end marker", "cut short"}},
        {"J2K garbled", "syntax/693_J2KR.dcm", garbleStream, {"does not decode"}},
        {"J2K of another size",
         "syntax/693_J2KR.dcm",
         [](const fs::path& f) {
             modify(f, [](DcmDataset& ds) { ds.putAndInsertUint16(DCM_Columns, 256); });
         },
         {"header says 256x512", "is 512x512"}},
        {"JPEG lossless cut", "syntax/JPEG-LL.dcm", cutStream(0.5), {"end marker", "cut short"}},
        {"JPEG lossless garbled", "syntax/JPEG-LL.dcm", garbleStream, {"does not decode"}},
        {"JPEG-LS cut", "syntax/emri_small_jpeg_ls_lossless.dcm", cutStream(0.5), {"end marker"}},
        {"RLE cut", "syntax/emri_small_RLE.dcm", cutStream(0.3), {"RLE"}},
        {"a frame missing",
         "syntax/emri_small_RLE.dcm",
         [](const fs::path& f) { modify(f, [](DcmDataset& ds) { editFragment(ds, {}, true); }); },
         {"9 fragment(s) for 10 frame(s)"}},
    };
    for (const Damage& d : damages) {
        SCOPED_TRACE(d.name);
        const fs::path source = sharedData(d.shared);
        const fs::path file = dir / (d.name + ".dcm");
        fs::copy_file(
            fs::is_directory(source)
                ? dicom::slicesOf(dicom::copyOfSeries(dir / "series", d.shared, 1)).front()
                : source,
            file, fs::copy_options::overwrite_existing);
        fs::permissions(file, fs::perms::owner_write, fs::perm_options::add);
        ASSERT_NO_THROW(io::verifyDicomInstance(file.string(),
                                                [](const io::InstanceHeader&) { return "whole"; }));
        d.apply(file);
        const std::string m = messageOf([&] {
            io::verifyDicomInstance(file.string(), [](const io::InstanceHeader& h) {
                return "NAMED (" + h.sopUid + ")";
            });
        });
        EXPECT_EQ(m.rfind("NAMED (", 0), 0u) << m;
        for (const std::string& w : d.words)
            EXPECT_TRUE(contains(m, w)) << "\"" << w << "\" not in: " << m;
    }
}

TEST(DicomVerify, UidsAreDigitsAndDotsWithoutEmptyComponents) {
    for (const char* good : {"1", "1.2.840.10008.1.2", "0.0", "1.02.3"})
        EXPECT_TRUE(io::isDicomUid(good)) << good;
    for (const char* bad : {"", ".", "..", "1..2", ".1", "1.", "1.2/3", "../x", "1.2.3a", "1 2"})
        EXPECT_FALSE(io::isDicomUid(bad)) << bad;
    EXPECT_TRUE(io::isDicomUid(std::string(64, '1')));
    EXPECT_FALSE(io::isDicomUid(std::string(65, '1')));
}

// --- the store --------------------------------------------------------------------------------

class StudyStoreTest : public ::testing::Test {
  protected:
    fs::path root, outside, work;
    void SetUp() override {
        const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
        root = fs::path(outputDir()) / ("store-" + name);
        outside = fs::path(outputDir()) / ("store-" + name + "-outside");
        work = fs::path(outputDir()) / ("store-" + name + "-work");
        for (const fs::path& p : {root, outside, work}) {
            fs::remove_all(p);
        }
        fs::create_directories(outside);
        fs::create_directories(work);
    }
    // The first n image files of a shared series (by name), copied into the import's folder.
    static void stage(const std::string& series, const std::string& staging, int n) {
        for (const fs::path& f : dicom::slicesOf(sharedData(series))) {
            if (n == 0)
                break;
            if (f.filename() == "DIRFILE" || f.filename().string().rfind("LICENSE", 0) == 0)
                continue;
            const fs::path to = fs::path(staging) / f.filename();
            fs::copy_file(f, to);
            fs::permissions(to, fs::perms::owner_write, fs::perm_options::add);
            --n;
        }
    }
    static void stageFiles(const fs::path& folder, const std::string& staging) {
        for (const fs::path& f : dicom::slicesOf(folder))
            fs::copy_file(f, fs::path(staging) / f.filename());
    }
    // Nothing was written outside the store, and its index holds together.
    void expectSound() const {
        EXPECT_EQ(filesUnder(outside), 0) << "written outside the store";
        EXPECT_EQ(indexIntegrity(root), "ok");
    }
};

TEST_F(StudyStoreTest, AnImportIsIndexedAndFound) {
    REQUIRE_SHARED_DATA();
    io::net::StudyStore store(root.string());
    EXPECT_FALSE(store.find(kStudy));
    const std::string staging = store.beginImport();
    stage("ct/philips-phantom-5mm", staging, 3);
    const io::net::CommittedImport c = store.commitImport(staging, kStudy, "", kSource);
    EXPECT_EQ(c.folder, (root / "studies" / kStudy).string());
    EXPECT_EQ(c.instances, 3);
    EXPECT_FALSE(fs::exists(staging));
    const io::net::StoreCounts n = store.counts();
    EXPECT_EQ(n.patients, 1);
    EXPECT_EQ(n.studies, 1);
    EXPECT_EQ(n.series, 1);
    EXPECT_EQ(n.files, 3);
    EXPECT_TRUE(store.find(kStudy));
    EXPECT_TRUE(store.find(kStudy, kSeries));
    EXPECT_EQ(store.seriesWithNumber(kStudy, 201).value_or(""), kSeries);
    EXPECT_FALSE(store.seriesWithNumber(kStudy, 7));
    for (const std::string& f : store.indexedFiles())
        EXPECT_TRUE(fs::is_regular_file(f)) << f;
    const io::net::StoreCheck check = io::net::StudyStore::check(root.string());
    EXPECT_TRUE(check.ok()) << (check.problems.empty() ? check.index : check.problems[0].problem);
    EXPECT_EQ(check.verified, 3);

    // A file gone behind the store's back: the study is no longer held (it will be fetched).
    fs::remove(store.indexedFiles().front());
    EXPECT_FALSE(store.find(kStudy));
    expectSound();
}

TEST_F(StudyStoreTest, OneSeriesIsNotTheWholeStudy) {
    REQUIRE_SHARED_DATA();
    io::net::StudyStore store(root.string());
    const std::string staging = store.beginImport();
    stage("ct/philips-phantom-5mm", staging, 2);
    store.commitImport(staging, kStudy, kSeries, kSource);
    EXPECT_TRUE(store.find(kStudy, kSeries));
    EXPECT_FALSE(store.find(kStudy)) << "a series import does not make the study whole";
}

TEST_F(StudyStoreTest, AForeignFileIndexesNothingAndMovesNothing) {
    REQUIRE_SHARED_DATA();
    io::net::StudyStore store(root.string());
    const std::string staging = store.beginImport();
    stage("ct/philips-phantom-5mm", staging, 2);
    stage("ct/ge-head-tilt-gaps", staging, 1);  // another study
    const std::string m = messageOf([&] { store.commitImport(staging, kStudy, "", kSource); });
    EXPECT_TRUE(contains(m, kSource)) << m;
    EXPECT_TRUE(contains(m, "belongs to study")) << m;
    EXPECT_FALSE(contains(m, "incoming")) << "a temporary path in: " << m;
    EXPECT_EQ(store.counts().files, 0);
    EXPECT_FALSE(fs::exists(root / "studies" / kStudy));
    store.abandonImport(staging);
    EXPECT_FALSE(fs::exists(staging));

    const std::string notDicom = store.beginImport();
    std::ofstream(fs::path(notDicom) / "x.dcm") << "not DICOM";
    EXPECT_THROW(store.commitImport(notDicom, kStudy, "", kSource), InputError);
    EXPECT_EQ(store.counts().files, 0);
}

// A retrieve whose instance arrived cut short stores nothing of the study, says which instance
// from which archive, and the study is stored whole when it comes again.
TEST_F(StudyStoreTest, ATruncatedInstanceIsNotStoredAndTheStudyStoresAfter) {
    REQUIRE_SHARED_DATA();
    io::net::StudyStore store(root.string());
    const std::string staging = store.beginImport();
    stage("ct/philips-phantom-5mm", staging, 5);
    const fs::path cut = dicom::slicesOf(staging)[2];
    const std::string sop = headerOf(cut).sopUid;
    ASSERT_FALSE(sop.empty());
    fs::resize_file(cut, fs::file_size(cut) - 1000);
    const std::string m = messageOf([&] { store.commitImport(staging, kStudy, "", kSource); });
    for (const std::string& w : {std::string(kSource), sop, std::string(kStudy),
                                 std::string("cut short"), std::string("nothing of study")})
        EXPECT_TRUE(contains(m, w)) << "\"" << w << "\" not in: " << m;
    EXPECT_FALSE(contains(m, "incoming")) << "a temporary path in: " << m;
    store.abandonImport(staging);
    EXPECT_EQ(store.counts().files, 0);
    EXPECT_EQ(store.counts().studies, 0);
    EXPECT_EQ(filesUnder(root / "studies"), 0);
    EXPECT_EQ(filesUnder(root / "incoming"), 0);
    expectSound();

    const std::string again = store.beginImport();
    stage("ct/philips-phantom-5mm", again, 5);
    EXPECT_EQ(store.commitImport(again, kStudy, "", kSource).instances, 5);
    EXPECT_TRUE(store.find(kStudy));
    expectSound();
}

// Held files that change behind the store's back (garbage in place, deleted, cut, a symbolic
// link to a copy outside) are not held: the study is fetched (here: imported) again and then held
// whole; a file only touched (its times changed, its bytes not) stays held.
TEST_F(StudyStoreTest, AFileThatChangesIsNoLongerHeldAndComesAgain) {
    REQUIRE_SHARED_DATA();
    const fs::path folder = dicom::copyOfSeries(work / "phantom", "ct/philips-phantom-5mm", 6);
    io::net::StudyStore store(root.string());
    ASSERT_EQ(store.importFolder(folder.string()).instances, 6);
    const std::vector<std::pair<std::string, std::function<void(const fs::path&)>>> damages = {
        {"garbage in place", garbleFile},
        {"deleted", [](const fs::path& f) { fs::remove(f); }},
        {"cut short", [](const fs::path& f) { fs::resize_file(f, fs::file_size(f) / 2); }},
        {"one byte changed",
         [](const fs::path& f) {
             std::string b = readBytes(f);
             b[b.size() - 10] ^= 1;
             writeBytes(f, b);
         }},
        {"a link to a copy outside",
         [&](const fs::path& f) { replaceByLink(f, outside / "copy.dcm"); }},
    };
    for (const auto& [name, damage] : damages) {
        SCOPED_TRACE(name);
        const fs::path victim = store.indexedFiles()[3];
        damage(victim);
        EXPECT_FALSE(store.find(kStudy)) << "held with a damaged file";
        EXPECT_FALSE(store.find(kStudy, kSeries));
        for (const io::net::StoredStudyEntry& e : store.studies())
            EXPECT_TRUE(e.series.empty()) << "a series listed with a damaged file";
        const io::net::StoreCheck check = io::net::StudyStore::check(root.string());
        ASSERT_EQ(check.problems.size(), 1u);
        EXPECT_EQ(check.problems[0].path, victim.lexically_relative(root).string());
        EXPECT_EQ(check.problems[0].studyUid, kStudy);
        EXPECT_EQ(check.verified, 5);
        EXPECT_EQ(check.index, "ok");

        const io::net::ImportResult r = store.importFolder(folder.string());  // fetched again
        EXPECT_EQ(r.instances, 6);
        EXPECT_TRUE(store.find(kStudy));
        EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(victim)));
        EXPECT_TRUE(io::net::StudyStore::check(root.string()).ok());
        EXPECT_EQ(store.counts().files, 6);
        fs::remove_all(outside);
        fs::create_directories(outside);
        expectSound();
    }
    // An instance damaged here that does not come again (the archive has it no more): its row
    // and file go, the study is held with what came.
    const fs::path gone = store.indexedFiles()[2];
    garbleFile(gone);
    const std::string goneSop = gone.stem().string();
    for (const fs::path& f : dicom::slicesOf(folder))
        if (headerOf(f).sopUid == goneSop)
            fs::remove(f);
    EXPECT_EQ(store.importFolder(folder.string()).instances, 5);
    EXPECT_TRUE(store.find(kStudy));
    EXPECT_EQ(store.counts().files, 5);
    EXPECT_FALSE(fs::exists(gone));
    EXPECT_TRUE(io::net::StudyStore::check(root.string()).ok());

    // Touched, and copied back byte for byte: the same content, still held.
    const fs::path f = store.indexedFiles()[1];
    fs::last_write_time(f, fs::last_write_time(f) - std::chrono::hours(5));
    const std::string bytes = readBytes(f);
    fs::remove(f);
    writeBytes(f, bytes);
    EXPECT_TRUE(store.find(kStudy));
}

TEST_F(StudyStoreTest, ADamagedIndexSaysSoAndIsRebuiltFromTheFiles) {
    REQUIRE_SHARED_DATA();
    const fs::path folder = dicom::copyOfSeries(work / "phantom", "ct/philips-phantom-5mm", 4);
    {
        io::net::StudyStore store(root.string());
        store.importFolder(folder.string());
    }
    // Rebuilt while the old index reads: the study stays whole.
    io::net::StoreRebuild r = io::net::StudyStore::rebuild(root.string());
    EXPECT_EQ(r.counts.files, 4);
    EXPECT_TRUE(r.left.empty());
    EXPECT_TRUE(io::net::StudyStore(root.string()).find(kStudy));
    expectSound();

    writeBytes(root / "index.sqlite", std::string(8192, 'x'));
    const std::string m = messageOf([&] { io::net::StudyStore store(root.string()); });
    for (const std::string& w : {(root / "index.sqlite").string(), std::string("damaged"),
                                 std::string("file is not a database"),
                                 "clearview-render --store-rebuild --store " + root.string()})
        EXPECT_TRUE(contains(m, w)) << "\"" << w << "\" not in: " << m;
    EXPECT_THROW(io::net::StudyStore store(root.string()), InputError);
    const io::net::StoreCheck check = io::net::StudyStore::check(root.string());
    EXPECT_FALSE(check.ok());
    EXPECT_EQ(check.index.rfind("damaged", 0), 0u) << check.index;
    ASSERT_FALSE(check.problems.empty());
    EXPECT_EQ(check.problems[0].path, "index.sqlite");
    EXPECT_TRUE(contains(check.problems[0].problem, "--store-rebuild"))
        << check.problems[0].problem;

    // A damaged file and a planted link among the good ones: left out, removed, nothing outside.
    const fs::path seriesDir = root / "studies" / kStudy / kSeries;
    writeBytes(seriesDir / "1.2.3.dcm", "half an instance");
    fs::create_symlink(outside, seriesDir / "1.2.4.dcm");
    writeBytes(outside / "keep.txt", "the user's");
    r = io::net::StudyStore::rebuild(root.string());
    EXPECT_EQ(r.counts.files, 4);
    EXPECT_EQ(r.counts.series, 1);
    ASSERT_EQ(r.left.size(), 2u);
    EXPECT_EQ(r.left[0].path, "studies/" + std::string(kStudy) + "/" + kSeries + "/1.2.3.dcm");
    EXPECT_TRUE(contains(r.left[0].problem, "not DICOM")) << r.left[0].problem;
    EXPECT_TRUE(contains(r.left[1].problem, "symbolic link")) << r.left[1].problem;
    EXPECT_FALSE(fs::exists(fs::symlink_status(seriesDir / "1.2.4.dcm")));
    EXPECT_FALSE(fs::exists(seriesDir / "1.2.3.dcm"));
    EXPECT_EQ(readBytes(outside / "keep.txt"), "the user's");
    fs::remove(outside / "keep.txt");
    EXPECT_FALSE(fs::exists(root / "index.rebuild.sqlite"));
    expectSound();
    io::net::StudyStore store(root.string());
    EXPECT_TRUE(store.find(kStudy, kSeries));
    EXPECT_FALSE(store.find(kStudy)) << "whole, though the old index could not say so";
    EXPECT_TRUE(io::net::StudyStore::check(root.string()).ok());
    EXPECT_THROW(io::net::StudyStore::check((root / "nothing-here").string()), InputError);
}

// A rebuild killed (SIGKILL) at any moment leaves the store as it was, or remade whole: the old
// index is replaced only by a complete new one; what a killed rebuild left goes with the next.
TEST_F(StudyStoreTest, AKilledRebuildLeavesTheOldIndexOrTheNewOne) {
    REQUIRE_SHARED_DATA();
    {
        io::net::StudyStore store(root.string());
        ASSERT_EQ(store.importFolder(sharedData("ct")).instances, 110);
    }
    int killed = 0;
    for (int delayMs = 0; delayMs < 120; delayMs += 6) {
        const pid_t child = ::fork();
        if (child == 0) {
            try {
                io::net::StudyStore::rebuild(root.string());
            } catch (...) {
            }
            ::_exit(0);
        }
        ASSERT_GT(child, 0);
        std::this_thread::sleep_for(std::chrono::milliseconds(delayMs));
        ::kill(child, SIGKILL);
        int raw = 0;
        ::waitpid(child, &raw, 0);
        killed += WIFSIGNALED(raw) ? 1 : 0;
        SCOPED_TRACE("killed after " + std::to_string(delayMs) + " ms");
        ASSERT_EQ(indexIntegrity(root), "ok");
        io::net::StudyStore store(root.string());
        EXPECT_EQ(store.counts().files, 110);
        EXPECT_EQ(store.counts().studies, 3);
        EXPECT_TRUE(store.find(kStudy));
    }
    EXPECT_GE(killed, 3) << "every rebuild finished before it could be killed";
    writeBytes(root / "index.rebuild.sqlite-journal", "a killed rebuild's");
    EXPECT_EQ(io::net::StudyStore::rebuild(root.string()).counts.files, 110);
    EXPECT_FALSE(fs::exists(root / "index.rebuild.sqlite"));
    EXPECT_FALSE(fs::exists(root / "index.rebuild.sqlite-journal"));
    EXPECT_TRUE(io::net::StudyStore::check(root.string()).ok());
}

// A symbolic link planted anywhere inside the store sends no write outside it: the commit is
// refused naming it, nothing is indexed, and the study stores once the link is gone.
TEST_F(StudyStoreTest, ASymbolicLinkInsideTheStoreSendsNothingOutside) {
    REQUIRE_SHARED_DATA();
    {
        io::net::StudyStore store(root.string());
        for (const fs::path& planted :
             {root / "studies" / kStudy, root / "studies" / kStudy / kSeries}) {
            SCOPED_TRACE(planted.string());
            fs::create_directories(planted.parent_path());
            fs::create_symlink(outside, planted);
            const std::string staging = store.beginImport();
            stage("ct/philips-phantom-5mm", staging, 2);
            const std::string m =
                messageOf([&] { store.commitImport(staging, kStudy, "", kSource); });
            EXPECT_TRUE(contains(m, "symbolic link")) << m;
            EXPECT_TRUE(contains(m, planted.lexically_relative(root).string())) << m;
            EXPECT_TRUE(contains(m, "nothing of study")) << m;
            store.abandonImport(staging);
            EXPECT_EQ(store.counts().files, 0);
            expectSound();
            fs::remove(planted);
        }
        const std::string staging = store.beginImport();
        stage("ct/philips-phantom-5mm", staging, 2);
        EXPECT_EQ(store.commitImport(staging, kStudy, "", kSource).instances, 2);
        EXPECT_TRUE(store.find(kStudy));
    }
    // The store's own folders as links: refused on opening, nothing followed.
    for (const char* own : {"studies", "incoming"}) {
        SCOPED_TRACE(own);
        const fs::path moved = root.string() + "-" + own;
        fs::rename(root / own, moved);
        fs::create_symlink(outside, root / own);
        const std::string m = messageOf([&] { io::net::StudyStore store(root.string()); });
        EXPECT_TRUE(contains(m, "symbolic link")) << m;
        fs::remove(root / own);
        fs::rename(moved, root / own);
        expectSound();
    }
    // The index itself a link: not opened through it.
    fs::rename(root / "index.sqlite", root.string() + "-index");
    writeBytes(outside / "index.sqlite", "the user's");
    fs::create_symlink(outside / "index.sqlite", root / "index.sqlite");
    EXPECT_THROW(io::net::StudyStore store(root.string()), OutputError);
    EXPECT_EQ(readBytes(outside / "index.sqlite"), "the user's");
    fs::remove(outside / "index.sqlite");
    fs::remove(root / "index.sqlite");
    fs::rename(root.string() + "-index", root / "index.sqlite");
    // A dead import's folder that is a link: the link goes, not what it points to.
    writeBytes(outside / "keep.dcm", "the user's");
    fs::create_symlink(outside, root / "incoming" / "999999999-1-0");
    { io::net::StudyStore store(root.string()); }
    EXPECT_FALSE(fs::exists(fs::symlink_status(root / "incoming" / "999999999-1-0")));
    EXPECT_EQ(readBytes(outside / "keep.dcm"), "the user's");
}

// One Series or SOP Instance UID in two studies: refused naming both, nothing of the second
// stored, the first untouched.
TEST_F(StudyStoreTest, AUidReusedByAnotherStudyIsRefusedNamingBoth) {
    REQUIRE_SHARED_DATA();
    io::net::StudyStore store(root.string());
    std::string staging = store.beginImport();
    stage("ct/philips-phantom-5mm", staging, 3);
    store.commitImport(staging, kStudy, "", kSource);
    const std::string other = "1.2.826.0.1.3680043.9.7777.1";

    // The series UID again, in another study (the instances' own UIDs new).
    const fs::path sameSeries =
        dicom::copyOfSeries(work / "same-series", "ct/philips-phantom-5mm", 3);
    int n = 0;
    for (const fs::path& f : dicom::slicesOf(sameSeries))
        dicom::modify(f, [&](DcmDataset& ds) {
            ds.putAndInsertString(DCM_StudyInstanceUID, other.c_str());
            ds.putAndInsertString(DCM_SOPInstanceUID,
                                  (other + ".5." + std::to_string(++n)).c_str());
        });
    // The instances' UIDs again, in another study and series.
    const fs::path sameSop = dicom::copyOfSeries(work / "same-sop", "ct/philips-phantom-5mm", 3);
    dicom::modifyAll(sameSop, [&](DcmDataset& ds) {
        ds.putAndInsertString(DCM_StudyInstanceUID, other.c_str());
        ds.putAndInsertString(DCM_SeriesInstanceUID, (other + ".2").c_str());
    });
    for (const auto& [folder, words] :
         {std::pair{sameSeries, std::vector<std::string>{kSeries, "one Series Instance UID"}},
          std::pair{sameSop, std::vector<std::string>{other + ".2", "one SOP Instance UID"}}}) {
        SCOPED_TRACE(folder.string());
        staging = store.beginImport();
        stageFiles(folder, staging);
        const std::string m = messageOf([&] { store.commitImport(staging, other, "", kSource); });
        for (const std::string& w : words)
            EXPECT_TRUE(contains(m, w)) << "\"" << w << "\" not in: " << m;
        EXPECT_TRUE(contains(m, kStudy)) << m;
        EXPECT_TRUE(contains(m, other)) << m;
        EXPECT_TRUE(contains(m, kSource)) << m;
        store.abandonImport(staging);
        EXPECT_EQ(store.counts().files, 3);
        EXPECT_EQ(store.counts().studies, 1);
        EXPECT_FALSE(fs::exists(root / "studies" / other));
        EXPECT_TRUE(store.find(kStudy));
        EXPECT_FALSE(store.find(other));
        expectSound();
    }
    // The same folder imported: the clash refused the same way, the message naming the file.
    const std::string m = messageOf([&] { store.importFolder(sameSop.string()); });
    EXPECT_TRUE(contains(m, sameSop.string() + "/I")) << "the user's file not named: " << m;
    EXPECT_TRUE(contains(m, kStudy)) << m;
    EXPECT_EQ(store.counts().files, 3);
}

// One SOP Instance UID twice in one retrieve: with the same bytes it is stored (and counted) once,
// with other content the retrieve is refused.
TEST_F(StudyStoreTest, ADuplicateInstanceIsStoredOnceAndOneWithOtherContentRefused) {
    REQUIRE_SHARED_DATA();
    io::net::StudyStore store(root.string());
    std::string staging = store.beginImport();
    stage("ct/philips-phantom-5mm", staging, 3);
    const fs::path first = dicom::slicesOf(staging).front();
    const std::string sop = headerOf(first).sopUid;
    dicom::modify(
        first, [](DcmDataset& ds) { ds.putAndInsertString(DCM_ImageComments, "other"); },
        fs::path(staging) / "zz-other.dcm");
    std::string m = messageOf([&] { store.commitImport(staging, kStudy, "", kSource); });
    for (const std::string& w :
         {sop, std::string(kSource), std::string("came twice with different content")})
        EXPECT_TRUE(contains(m, w)) << "\"" << w << "\" not in: " << m;
    store.abandonImport(staging);
    EXPECT_EQ(store.counts().files, 0);
    expectSound();

    staging = store.beginImport();
    stage("ct/philips-phantom-5mm", staging, 3);
    fs::copy_file(dicom::slicesOf(staging).front(), fs::path(staging) / "zz-again.dcm");
    const io::net::CommittedImport c = store.commitImport(staging, kStudy, "", kSource);
    EXPECT_EQ(c.instances, 3);
    EXPECT_EQ(store.counts().files, 3);
    EXPECT_EQ(filesUnder(root / "studies"), 3);
    expectSound();
}

// A UID becomes a path only when it is a DICOM UID: "..", slashes and empty components never do.
TEST_F(StudyStoreTest, AUidThatIsNotADicomUidNeverBecomesAPath) {
    REQUIRE_SHARED_DATA();
    io::net::StudyStore store(root.string());
    for (const char* bad : {"..", "1..2", "../../outside", "1.2/3"}) {
        const std::string staging = store.beginImport();
        stage("ct/philips-phantom-5mm", staging, 1);
        EXPECT_THROW(store.commitImport(staging, bad, "", kSource), InputError) << bad;
        EXPECT_FALSE(store.find(bad));
        store.abandonImport(staging);
    }
    const std::string staging = store.beginImport();
    stage("ct/philips-phantom-5mm", staging, 2);
    dicom::modify(dicom::slicesOf(staging).front(), [&](DcmDataset& ds) {
        ds.putAndInsertString(DCM_SOPInstanceUID, "../../../outside/x");
    });
    const std::string m = messageOf([&] { store.commitImport(staging, kStudy, "", kSource); });
    EXPECT_TRUE(contains(m, "not a DICOM UID")) << m;
    store.abandonImport(staging);
    EXPECT_EQ(filesUnder(root / "studies"), 0);
    expectSound();
}

// An index written before files had a size and a digest: its files are not held (fetched again)
// until --store-rebuild has read them.
TEST_F(StudyStoreTest, AnEarlierIndexHoldsNothingUntilRebuilt) {
    REQUIRE_SHARED_DATA();
    const fs::path seriesDir = root / "studies" / kStudy / kSeries;
    fs::create_directories(seriesDir);
    fs::create_directories(root / "incoming");
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((root / "index.sqlite").c_str(), &db), SQLITE_OK);
    std::string sql =
        "CREATE TABLE patients (patient_key INTEGER PRIMARY KEY, patient_id TEXT NOT NULL, "
        "patient_name TEXT NOT NULL, UNIQUE (patient_id, patient_name));"
        "CREATE TABLE studies (study_uid TEXT PRIMARY KEY, patient_key INTEGER NOT NULL, "
        "study_date TEXT NOT NULL, accession TEXT NOT NULL, description TEXT NOT NULL, "
        "complete INTEGER NOT NULL DEFAULT 0);"
        "CREATE TABLE series (series_uid TEXT PRIMARY KEY, study_uid TEXT NOT NULL, number "
        "INTEGER, modality TEXT NOT NULL, description TEXT NOT NULL);"
        "CREATE TABLE files (sop_uid TEXT PRIMARY KEY, series_uid TEXT NOT NULL, path TEXT NOT "
        "NULL);"
        "INSERT INTO patients VALUES (1, 'PLASTIC', '');"
        "INSERT INTO studies VALUES ('" +
        std::string(kStudy) + "', 1, '', '', '', 1);" + "INSERT INTO series VALUES ('" + kSeries +
        "', '" + kStudy + "', 201, 'CT', '');";
    for (const fs::path& f :
         dicom::slicesOf(dicom::copyOfSeries(work / "phantom", "ct/philips-phantom-5mm", 3))) {
        const std::string sop = headerOf(f).sopUid;
        fs::copy_file(f, seriesDir / (sop + ".dcm"));
        sql += "INSERT INTO files VALUES ('" + sop + "', '" + kSeries + "', 'studies/" + kStudy +
               "/" + kSeries + "/" + sop + ".dcm');";
    }
    ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
    {
        io::net::StudyStore store(root.string());
        EXPECT_EQ(store.counts().files, 3);
        EXPECT_FALSE(store.find(kStudy)) << "held without a digest to check it by";
        EXPECT_FALSE(store.find(kStudy, kSeries));
    }
    const io::net::StoreCheck check = io::net::StudyStore::check(root.string());
    ASSERT_EQ(check.problems.size(), 3u);
    EXPECT_TRUE(contains(check.problems[0].problem, "earlier version"))
        << check.problems[0].problem;
    const io::net::StoreRebuild r = io::net::StudyStore::rebuild(root.string());
    EXPECT_EQ(r.counts.files, 3);
    EXPECT_TRUE(r.left.empty());
    io::net::StudyStore store(root.string());
    EXPECT_TRUE(store.find(kStudy)) << "whole as the earlier index said, every file indexed again";
    EXPECT_TRUE(io::net::StudyStore::check(root.string()).ok());
    expectSound();
}

TEST_F(StudyStoreTest, AnAbandonedImportIsClearedOnOpening) {
    fs::create_directories(root / "incoming" / "999999999-1-0");  // no such process
    std::ofstream(root / "incoming" / "999999999-1-0" / "i1.dcm") << "half";
    std::string mine;
    {
        io::net::StudyStore store(root.string());
        EXPECT_FALSE(fs::exists(root / "incoming" / "999999999-1-0"));
        mine = store.beginImport();  // this process's: kept while it runs
    }
    io::net::StudyStore again(root.string());
    EXPECT_TRUE(fs::exists(mine));
}

// Every file under a folder with its size and modification time: what "unchanged" is checked by.
std::map<std::string, std::pair<std::uintmax_t, fs::file_time_type>> listing(const fs::path& dir) {
    std::map<std::string, std::pair<std::uintmax_t, fs::file_time_type>> out;
    for (const auto& f : fs::recursive_directory_iterator(dir))
        if (f.is_regular_file())
            out[f.path().string()] = {f.file_size(), f.last_write_time()};
    return out;
}

TEST_F(StudyStoreTest, AFolderIsImportedStudyByStudyAndLeftAsItWas) {
    REQUIRE_SHARED_DATA();
    const fs::path ct = sharedData("ct");
    const auto before = listing(ct);
    io::net::StudyStore store(root.string());
    std::vector<std::pair<int, int>> calls;
    const io::net::ImportResult r = store.importFolder(ct.string(), [&](int done, int expected) {
        calls.emplace_back(done, expected);
        return true;
    });
    EXPECT_EQ(listing(ct), before) << "the user's folder was written to";
    // 28 + 54 + 28 images; the two DIRFILE indexes, the licence and the 20 anonymised
    // TotalSegmentator slices without Study or SOP Instance UIDs (nothing to index them by) not.
    EXPECT_EQ(r.instances, 110);
    EXPECT_EQ(r.skipped, 23);
    ASSERT_EQ(calls.size(), 110u);
    for (std::size_t i = 0; i < calls.size(); ++i)
        EXPECT_EQ(calls[i], std::make_pair(int(i) + 1, 110));
    const io::net::StoreCounts c = store.counts();
    EXPECT_EQ(c.files, 110);
    EXPECT_EQ(c.series, 3);
    EXPECT_EQ(int(r.studyFolders.size()), c.studies);
    EXPECT_EQ(filesUnder(root / "incoming"), 0);

    const std::vector<io::net::StoredStudyEntry> studies = store.studies();
    ASSERT_EQ(int(studies.size()), c.studies);
    bool phantom = false;
    for (const io::net::StoredStudyEntry& e : studies) {
        EXPECT_TRUE(e.whole) << e.studyUid;
        EXPECT_TRUE(store.find(e.studyUid)) << e.studyUid;
        EXPECT_EQ(e.folder, (root / "studies" / e.studyUid).string());
        if (e.studyUid != kStudy)
            continue;
        phantom = true;
        EXPECT_EQ(e.patientId, "PLASTIC");
        EXPECT_EQ(e.studyDate, "20150206");
        for (const io::net::StoredSeries& x : e.series) {
            EXPECT_EQ(filesUnder(x.folder), x.files) << x.folder;
            if (x.seriesUid == kSeries) {
                EXPECT_EQ(x.number.value_or(0), 201);
                EXPECT_EQ(x.files, 28);
                EXPECT_EQ(x.modality, "CT");
            }
        }
    }
    EXPECT_TRUE(phantom) << "the Philips phantom's study is not listed";

    // A file gone from the store: its series is no longer listed, and the study not whole.
    fs::remove(fs::path(store.find(kStudy, kSeries).value()) /
               fs::directory_iterator(*store.find(kStudy, kSeries))->path().filename());
    for (const io::net::StoredStudyEntry& e : store.studies())
        if (e.studyUid == kStudy) {
            EXPECT_FALSE(e.whole);
            for (const io::net::StoredSeries& x : e.series)
                EXPECT_NE(x.seriesUid, kSeries);
        }

    EXPECT_THROW(store.importFolder(sharedData("labels")), InputError) << "no DICOM there";
    EXPECT_THROW(store.importFolder((root / "no-such-folder").string()), InputError);
}

// A damaged instance in a folder is never imported, nor is its study: the message names the
// user's file. Once the file is whole again the folder imports.
TEST_F(StudyStoreTest, AFolderWithADamagedInstanceImportsNothingOfItsStudy) {
    REQUIRE_SHARED_DATA();
    const fs::path folder = dicom::copyOfSeries(work / "phantom", "ct/philips-phantom-5mm", 5);
    const fs::path victim = dicom::slicesOf(folder)[2];
    const std::string whole = readBytes(victim);
    io::net::StudyStore store(root.string());
    // Cut short: found while the folder is read, before anything is copied.
    fs::resize_file(victim, whole.size() - 2000);
    std::string m = messageOf([&] { store.importFolder(folder.string()); });
    EXPECT_TRUE(contains(m, victim.string())) << m;
    EXPECT_TRUE(contains(m, "cut short")) << m;
    EXPECT_TRUE(contains(m, "nothing was imported")) << m;
    EXPECT_EQ(store.counts().files, 0);
    // A header claiming more pixels than the file holds: found when the copy is read whole.
    writeBytes(victim, whole);
    dicom::modify(victim, [](DcmDataset& ds) { ds.putAndInsertUint16(DCM_Columns, 700); });
    m = messageOf([&] { store.importFolder(folder.string()); });
    EXPECT_TRUE(contains(m, victim.string())) << m;
    EXPECT_TRUE(contains(m, "pixel data holds")) << m;
    EXPECT_FALSE(contains(m, "incoming")) << "a temporary path in: " << m;
    EXPECT_EQ(store.counts().files, 0);
    EXPECT_EQ(filesUnder(root / "studies"), 0);
    EXPECT_EQ(filesUnder(root / "incoming"), 0);
    expectSound();
    writeBytes(victim, whole);
    EXPECT_EQ(store.importFolder(folder.string()).instances, 5);
    EXPECT_TRUE(store.find(kStudy));
}

TEST_F(StudyStoreTest, ACancelledImportIndexesNothingOfThatStudy) {
    REQUIRE_SHARED_DATA();
    io::net::StudyStore store(root.string());
    EXPECT_THROW(store.importFolder(sharedData("ct/philips-phantom-5mm"),
                                    [](int done, int) { return done < 5; }),
                 Cancelled);
    EXPECT_EQ(store.counts().files, 0);
    EXPECT_EQ(store.counts().studies, 0);
    EXPECT_TRUE(store.studies().empty());
    EXPECT_EQ(filesUnder(root / "incoming"), 0);
    EXPECT_EQ(filesUnder(root / "studies"), 0);
}

// An import killed (SIGKILL) while it copies: the next store opened clears its folder, the index
// names nothing of it, and the folder imports whole afterwards.
TEST_F(StudyStoreTest, AKilledImportLeavesTheIndexClean) {
    REQUIRE_SHARED_DATA();
    const std::string folder = sharedData("ct/philips-phantom-tilt");
    { io::net::StudyStore create(root.string()); }
    const pid_t child = ::fork();
    if (child == 0) {
        try {
            io::net::StudyStore store(root.string());
            store.importFolder(folder, [](int, int) {
                std::this_thread::sleep_for(std::chrono::milliseconds(30));
                return true;
            });
        } catch (...) {
        }
        ::_exit(0);
    }
    ASSERT_GT(child, 0);
    auto staged = [&] {
        int n = 0;
        std::error_code ec;
        for (const auto& d : fs::directory_iterator(root / "incoming", ec))
            n += filesUnder(d.path());
        return n;
    };
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (staged() < 10 && std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    const int copied = staged();
    ::kill(child, SIGKILL);
    int raw = 0;
    ::waitpid(child, &raw, 0);
    ASSERT_TRUE(WIFSIGNALED(raw)) << "the import finished before it could be killed";
    EXPECT_GE(copied, 10);
    EXPECT_GT(filesUnder(root / "incoming"), 0) << "the killed import left no folder";
    {
        io::net::StudyStore store(root.string());  // clears the dead import's folder
        EXPECT_EQ(filesUnder(root / "incoming"), 0);
        EXPECT_EQ(store.counts().files, 0);
        EXPECT_TRUE(store.studies().empty());
        EXPECT_EQ(filesUnder(root / "studies"), 0);
        const io::net::ImportResult r = store.importFolder(folder);
        EXPECT_EQ(r.instances, 54);
        EXPECT_EQ(store.counts().files, 54);
        for (const std::string& f : store.indexedFiles())
            EXPECT_TRUE(fs::is_regular_file(f)) << f;
    }
    EXPECT_EQ(indexIntegrity(root), "ok");
}

TEST(DicomNode, ParsesAetHostPortAndRefusesTheRest) {
    const io::net::DicomNode n = io::net::parseDicomNode("ORTHANC@127.0.0.1:4242");
    EXPECT_EQ(n.aet, "ORTHANC");
    EXPECT_EQ(n.host, "127.0.0.1");
    EXPECT_EQ(n.port, 4242);
    EXPECT_EQ(n.label(), "ORTHANC@127.0.0.1:4242");
    for (const char* bad :
         {"127.0.0.1:4242", "ORTHANC@127.0.0.1", "ORTHANC@:4242", "@h:1", "ORTHANC@h:0",
          "ORTHANC@h:70000", "ORTHANC@h:12x", "A_TITLE_LONGER_THAN_16@h:1", "BACK\\SLASH@h:1"})
        EXPECT_THROW(io::net::parseDicomNode(bad), UsageError) << bad;
    EXPECT_THROW(io::net::checkFindKey("Colour", "red"), UsageError);
    EXPECT_THROW(io::net::checkFindKey("StudyDate", "2015"), UsageError);
    EXPECT_THROW(io::net::checkFindKey("StudyDate", "20150101-2015"), UsageError);
    EXPECT_NO_THROW(io::net::checkFindKey("StudyDate", "20150101-20151231"));
    EXPECT_NO_THROW(io::net::checkFindKey("PatientName", "DOE*"));
}

}  // namespace
}  // namespace clearview::test
