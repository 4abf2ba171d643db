// The window's menus under Xvfb: in every menu, the menu bar included, each Alt letter (the
// character after a single '&') belongs to one entry only, so that Alt+letter reaches the entry
// it shows and not another.
#include <gtest/gtest.h>

#include <QAction>
#include <QMenu>
#include <QMenuBar>
#include <QTest>

#include <map>
#include <string>

#include "app/gui/MainWindow.h"

namespace clearview::app {
namespace {

// The Alt letter of a menu text, lower case; 0 when it has none. "&&" is a literal '&'.
QChar mnemonicOf(const QString& text) {
    for (int i = 0; i + 1 < text.size(); ++i)
        if (text[i] == '&') {
            if (text[i + 1] != '&')
                return text[i + 1].toLower();
            ++i;
        }
    return QChar(0);
}

// Checks one menu's entries, then the menus under it; `path` names it in messages.
void checkMenu(const QList<QAction*>& actions, const std::string& path) {
    std::map<QChar, QString> byLetter;
    for (QAction* a : actions) {
        if (a->isSeparator() || a->text().isEmpty())
            continue;
        const QString text = a->text();
        const QChar letter = mnemonicOf(text);
        if (!letter.isNull()) {
            const auto [at, fresh] = byLetter.emplace(letter, text);
            EXPECT_TRUE(fresh) << path << ": \"" << text.toStdString() << "\" and \""
                               << at->second.toStdString() << "\" share the Alt letter "
                               << QString(letter).toStdString();
        }
        if (QMenu* sub = a->menu())
            checkMenu(sub->actions(), path + " > " + QString(text).remove('&').toStdString());
    }
}

TEST(MenuGuiTest, EveryEntryHasItsOwnAltLetter) {
    MainWindow window;
    window.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
    ASSERT_FALSE(window.menuBar()->actions().isEmpty());
    checkMenu(window.menuBar()->actions(), "the menu bar");
}

TEST(MenuGuiTest, TheLetterIsTheOneAfterASingleAmpersand) {
    EXPECT_EQ(mnemonicOf("&File"), QChar('f'));
    EXPECT_EQ(mnemonicOf("Skin && &Bone"), QChar('b'));
    EXPECT_TRUE(mnemonicOf("Skin && Bone").isNull());
    EXPECT_TRUE(mnemonicOf("Plain").isNull());
}

}  // namespace
}  // namespace clearview::app
