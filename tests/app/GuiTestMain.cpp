// main() of the window's test programs: without a display it runs itself again inside a private X
// server (xvfb-run), as CI does; the window's config folder (its recent studies) is one of the
// test process's own, removed at the end; render set up and GL 4.5 core asked for, as the window's
// own main() does.
#include <gtest/gtest.h>

#include <QApplication>
#include <QSurfaceFormat>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include "app/common/RenderSetup.h"

int main(int argc, char** argv) {
    if (!std::getenv("DISPLAY") && !std::getenv("CLEARVIEW_IN_XVFB")) {
        setenv("CLEARVIEW_IN_XVFB", "1", 1);
        std::vector<char*> args = {const_cast<char*>("xvfb-run"), const_cast<char*>("-a"),
                                   const_cast<char*>("-s"),
                                   const_cast<char*>("-screen 0 1280x1024x24")};
        for (int i = 0; i < argc; ++i)
            args.push_back(argv[i]);
        args.push_back(nullptr);
        execvp("xvfb-run", args.data());
        std::perror("xvfb-run");
        return 1;
    }
    clearview::app::setUpRender();
    ::testing::InitGoogleTest(&argc, argv);
    char config[] = "/tmp/cv-gui-config-XXXXXX";
    if (!mkdtemp(config))
        return 1;
    setenv("XDG_CONFIG_HOME", config, 1);
    QSurfaceFormat format;
    format.setVersion(4, 5);
    format.setProfile(QSurfaceFormat::CoreProfile);
    QSurfaceFormat::setDefaultFormat(format);
    QApplication app(argc, argv);
    const int status = RUN_ALL_TESTS();
    std::filesystem::remove_all(config);
    return status;
}
