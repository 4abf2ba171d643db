// Every file in ../shared/data/syntax with its written-down outcome: decoded to the stated size,
// or refused with a message that names the file (and for undecodable pixel data its transfer
// syntax). A file the table does not name fails the test, so new data gets an expectation.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "core/Error.h"
#include "io/VolumeReaders.h"
#include "support/ImageCompare.h"

namespace clearview {
namespace {

namespace fs = std::filesystem;

struct Expected {
    std::array<int, 3> dims{0, 0, 0};  // all 0: refused
    const char* because = "";          // for refusals: a phrase the message must contain
};

const std::map<std::string, Expected>& expectations() {
    static const std::map<std::string, Expected> e = {
        {"693_J2KR.dcm", {{512, 512, 1}}},
        {"693_UNCI.dcm", {{512, 512, 1}}},
        {"693_UNCR.dcm", {{512, 512, 1}}},
        {"JPEG-LL.dcm", {{256, 1024, 1}}},
        {"JPEG2000_UNC.dcm", {{256, 1024, 1}}},
        {"eCT_Supplemental.dcm", {{512, 512, 2}}},
        {"emri_small.dcm", {{64, 64, 10}}},
        {"emri_small_RLE.dcm", {{64, 64, 10}}},
        {"emri_small_jpeg_2k_lossless.dcm", {{64, 64, 10}}},
        {"emri_small_jpeg_ls_lossless.dcm", {{64, 64, 10}}},
        {"liver_j2k.dcm", {{0, 0, 0}, "1-bit pixels"}},  // DICOM-SEG objects, not CT
        {"liver_rle.dcm", {{0, 0, 0}, "1-bit pixels"}},
        {"dicomParser/CT1_UNC.explicit_big_endian.dcm", {{512, 512, 1}}},
        {"dicomParser/CT1_UNC.explicit_little_endian.dcm", {{512, 512, 1}}},
        {"dicomParser/CT1_UNC.implicit_little_endian.dcm", {{512, 512, 1}}},
        {"dicomParser/deflate/image_dfl", {{512, 512, 1}}},
        {"dicomParser/deflate/report_dfl", {{0, 0, 0}, "not a volume format"}},  // no pixel data
        {"dicomParser/deflate/wave_dfl", {{0, 0, 0}, "not a volume format"}},
        {"dicomParser/encapsulated/multi-frame/CT0012.explicit_little_endian.dcm", {{512, 512, 2}}},
        {"dicomParser/encapsulated/multi-frame/CT0012.fragmented_no_bot_jpeg_baseline.51.dcm",
         {{0, 0, 0}, "12-bit JPEG Extended"}},
        {"dicomParser/encapsulated/multi-frame/CT0012.fragmented_no_bot_jpeg_lossless.57.dcm",
         {{512, 512, 2}}},
        {"dicomParser/encapsulated/multi-frame/CT0012.fragmented_no_bot_jpeg_lossless.70.dcm",
         {{512, 512, 2}}},
        {"dicomParser/encapsulated/multi-frame/CT0012.fragmented_no_bot_jpeg_ls.80.dcm",
         {{0, 0, 0}, "JPEG-LS Lossless"}},
        {"dicomParser/encapsulated/multi-frame/CT0012.fragmented_no_bot_jpeg_ls.81.dcm",
         {{0, 0, 0}, "JPEG-LS"}},
        {"dicomParser/encapsulated/multi-frame/CT0012.not_fragmented_bot_jpeg_ls.80.dcm",
         {{512, 512, 2}}},
        {"dicomParser/encapsulated/multi-frame/CT0012.not_fragmented_bot_rle.dcm", {{512, 512, 2}}},
        {"dicomParser/encapsulated/multi-frame/CT0012.not_fragmented_no_bot_jpeg_ls.80.dcm",
         {{512, 512, 2}}},
        {"dicomParser/encapsulated/multi-frame/CT0012.not_fragmented_no_bot_rle.dcm",
         {{512, 512, 2}}},
        {"dicomParser/encapsulated/multi-frame/IM00001.fragmented_no_bot_jpeg_baseline.50.dcm",
         {{0, 0, 0}, "colour"}},
        {"dicomParser/encapsulated/multi-frame/IM00001.implicit_little_endian.dcm",
         {{0, 0, 0}, "colour"}},
        {"dicomParser/encapsulated/single-frame/CT1_UNC.explicit_little_endian.dcm",
         {{512, 512, 1}}},
        {"dicomParser/encapsulated/single-frame/CT1_UNC.fragmented_bot_jpeg_ls.80.dcm",
         {{512, 512, 1}}},
        {"dicomParser/encapsulated/single-frame/CT1_UNC.fragmented_no_bot_jpeg_ls.80.dcm",
         {{512, 512, 1}}},
        {"dicomParser/encapsulated/single-frame/CT1_UNC.not_fragmented_bot_jpeg_ls.80.dcm",
         {{512, 512, 1}}},
        {"dicomParser/encapsulated/single-frame/CT1_UNC.not_fragmented_no_bot_jpeg_ls.80.dcm",
         {{512, 512, 1}}},
    };
    return e;
}

TEST(TransferSyntaxes, EveryFileHasItsWrittenDownOutcome) {
    REQUIRE_SHARED_DATA();
    const fs::path root = test::sharedData("syntax");
    int decoded = 0, refused = 0;
    for (const auto& entry : fs::recursive_directory_iterator(root)) {
        if (!entry.is_regular_file())
            continue;
        const std::string name = entry.path().filename().string();
        if (name == "README.md" || name.rfind("LICENSE", 0) == 0)
            continue;
        const std::string rel = fs::relative(entry.path(), root).string();
        const auto it = expectations().find(rel);
        ASSERT_NE(it, expectations().end()) << rel << " has no written-down expectation";
        const Expected& e = it->second;
        try {
            const Volume v = io::readVolumeFile(entry.path().string());
            EXPECT_EQ(v.grid.dims, e.dims) << rel;
            EXPECT_EQ(v.voxels.size(), v.grid.voxelCount()) << rel;
            ++decoded;
        } catch (const InputError& err) {
            const std::string msg = err.what();
            EXPECT_EQ(e.dims, (std::array<int, 3>{0, 0, 0})) << rel << " was refused: " << msg;
            EXPECT_NE(msg.find(name), std::string::npos) << "the message names the file: " << msg;
            EXPECT_NE(msg.find(e.because), std::string::npos) << rel << ": " << msg;
            ++refused;
        }
    }
    EXPECT_EQ(decoded + refused, int(expectations().size())) << "every listed file exists";
    EXPECT_GE(decoded, 20);
}

TEST(TransferSyntaxes, SameCtDecodesAlikeInEverySyntax) {
    REQUIRE_SHARED_DATA();
    // The CT1 slice stored uncompressed, big-endian, implicit VR and in four JPEG-LS variants.
    const Volume ref = io::readVolumeFile(
        test::sharedData("syntax/dicomParser/CT1_UNC.explicit_little_endian.dcm"));
    for (const char* other :
         {"syntax/dicomParser/CT1_UNC.explicit_big_endian.dcm",
          "syntax/dicomParser/CT1_UNC.implicit_little_endian.dcm",
          "syntax/dicomParser/encapsulated/single-frame/CT1_UNC.fragmented_bot_jpeg_ls.80.dcm",
          "syntax/dicomParser/encapsulated/single-frame/"
          "CT1_UNC.not_fragmented_no_bot_jpeg_ls.80.dcm"}) {
        const Volume v = io::readVolumeFile(test::sharedData(other));
        EXPECT_EQ(v.voxels, ref.voxels) << other;
        EXPECT_NEAR(length(v.grid.origin - ref.grid.origin), 0, 1e-4) << other;
    }
}

}  // namespace
}  // namespace clearview
