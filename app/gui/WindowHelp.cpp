// The Help menu (the keyboard and mouse table, About) and File > Open Recent: the studies opened
// last, kept in $XDG_CONFIG_HOME/ClearView/recent-studies.json across runs.
#include <QAction>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QHeaderView>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QRegularExpression>
#include <QStandardPaths>
#include <QTableWidget>
#include <QVBoxLayout>

#include "app/gui/ConfigFile.h"
#include "app/gui/MainWindow.h"

namespace clearview::app {

namespace {

constexpr int kMaxRecent = 10;

QString recentFile() {
    return QStandardPaths::writableLocation(QStandardPaths::GenericConfigLocation) +
           "/ClearView/recent-studies.json";
}

QJsonObject toJson(const StudyRequest& r) {
    return {{"dicom", QString::fromStdString(r.dicomFolder)},
            {"series", QString::fromStdString(r.series)},
            {"volume", QString::fromStdString(r.volumeFile)},
            {"labels", QString::fromStdString(r.labelsFile)},
            {"label_names", QString::fromStdString(r.labelNames)},
            {"sample", QString::fromStdString(r.sample)},
            {"remove_table", r.removeTable}};
}

StudyRequest fromJson(const QJsonObject& o) {
    StudyRequest r;
    r.dicomFolder = o["dicom"].toString().toStdString();
    r.series = o["series"].toString().toStdString();
    r.volumeFile = o["volume"].toString().toStdString();
    r.labelsFile = o["labels"].toString().toStdString();
    r.labelNames = o["label_names"].toString().toStdString();
    r.sample = o["sample"].toString().toStdString();
    r.removeTable = o["remove_table"].toBool();
    return r;
}

// Why an entry of the list is no study ("" when it is one): an object of strings (and a flag).
QString notAStudy(const QJsonValue& v) {
    if (!v.isObject())
        return "not an object";
    const QJsonObject o = v.toObject();
    for (const char* key : {"dicom", "series", "volume", "labels", "label_names", "sample"})
        if (o.contains(key) && !o.value(key).isString())
            return QString("\"%1\" is not text").arg(key);
    if (o.contains("remove_table") && !o.value("remove_table").isBool())
        return "\"remove_table\" is not true or false";
    return {};
}

// What the menu shows for a study: the folder's or file's name, with its labels' file.
QString describe(const StudyRequest& r) {
    QString what;
    if (!r.dicomFolder.empty())
        what = QDir(QString::fromStdString(r.dicomFolder)).dirName() + "/ (DICOM)";
    else if (!r.volumeFile.empty())
        what = QFileInfo(QString::fromStdString(r.volumeFile)).fileName();
    else
        what = "Sample: " + QString::fromStdString(r.sample.empty() ? "head" : r.sample);
    if (!r.labelsFile.empty())
        what += " + " + QFileInfo(QString::fromStdString(r.labelsFile)).fileName();
    if (r.removeTable)
        what += ", table removed";
    return what.replace('&', "&&");  // a menu text: & marks a mnemonic
}

// One row per action with a shortcut, by menu, in the order the menus show them.
void addShortcutRows(QTableWidget* table, QMenu* menu, const QString& path) {
    for (QAction* a : menu->actions()) {
        if (a->isSeparator())
            continue;
        QString name = a->text();
        name.remove(QRegularExpression("&(?!&)")).replace("&&", "&");
        if (a->menu()) {
            addShortcutRows(table, a->menu(), path + name + " > ");
            continue;
        }
        if (a->shortcut().isEmpty())
            continue;
        const int row = table->rowCount();
        table->insertRow(row);
        table->setItem(row, 0,
                       new QTableWidgetItem(a->shortcut().toString(QKeySequence::NativeText)));
        table->setItem(row, 1, new QTableWidgetItem(path + name));
    }
}

struct RecentList {
    std::vector<StudyRequest> studies;  // the first kMaxRecent good entries
    QString problem;                    // for one dialog: the file, or its bad entries
};

// The list as kept. A list that cannot be read, or entries that are no study, are said (the
// first few of them); the good entries are kept.
RecentList readRecent() {
    RecentList out;
    const ConfigJson config = readConfigJson(recentFile(), "the list of recent studies");
    if (!config.problem.isEmpty()) {
        out.problem = config.problem;
        return out;
    }
    const QJsonValue studies = config.object.value("studies");
    if (!config.exists || studies.isUndefined())
        return out;
    if (!studies.isArray()) {
        out.problem = printable(recentFile()) + ": \"studies\" is not a list";
        return out;
    }
    const QJsonArray list = studies.toArray();
    ProblemList problems;
    for (qsizetype i = 0; i < list.size(); ++i) {
        const QString why = notAStudy(list[i]);
        if (!why.isEmpty())
            problems.add(QString("entry %1: %2").arg(i + 1).arg(why));
        else if (out.studies.size() < std::size_t(kMaxRecent))
            out.studies.push_back(fromJson(list[i].toObject()));
    }
    if (problems.count() > 0)
        out.problem = QString("%1 of the %2 entries in %3 are no study, and were left out:\n%4")
                          .arg(problems.count())
                          .arg(list.size())
                          .arg(printable(recentFile()), problems.text());
    return out;
}

}  // namespace

std::vector<StudyRequest> MainWindow::recentStudies() const {
    return readRecent().studies;
}

void MainWindow::rememberStudy(const StudyRequest& request) {
    RecentList recent = readRecent();
    std::vector<StudyRequest>& list = recent.studies;
    std::erase(list, request);
    list.insert(list.begin(), request);
    if (list.size() > std::size_t(kMaxRecent))
        list.resize(std::size_t(kMaxRecent));
    QJsonArray array;
    for (const StudyRequest& r : list)
        array.append(toJson(r));
    QString problem = recent.problem;
    try {
        writeConfigJson(recentFile(), QJsonObject{{"version", 1}, {"studies", array}});
        if (!problem.isEmpty())
            problem += "\nA new list was written in its place.";
    } catch (const std::exception& e) {
        problem += (problem.isEmpty() ? "" : "\n") +
                   printable(QString::fromStdString(e.what()), 400) +
                   "\nFile > Open Recent keeps no list until it can be written.";
    }
    // Said once a run for each problem: the list is only a convenience, not worth a dialog on
    // every study opened.
    static QStringList told;
    if (!problem.isEmpty() && !told.contains(problem)) {
        told << problem;
        showError("The list of recent studies", problem);
    }
}

void MainWindow::buildRecentMenu(QMenu* file) {
    QMenu* recent = file->addMenu("Open &Recent");
    connect(recent, &QMenu::aboutToShow, this, [this, recent] {
        recent->clear();
        const std::vector<StudyRequest> list = recentStudies();
        for (std::size_t i = 0; i < list.size(); ++i) {
            const StudyRequest& r = list[i];
            const QString key = i < 9 ? QString("&%1 ").arg(i + 1) : QString("1&0 ");
            recent->addAction(key + describe(r), this, [this, r] { openStudy(r); });
        }
        if (list.empty())
            recent->addAction("(none yet)")->setEnabled(false);
        recent->addSeparator();
        recent->addAction("&Clear the List", this, [] { QFile::remove(recentFile()); })
            ->setEnabled(!list.empty());
    });
    connect(this, &MainWindow::studyLoaded, this, [this] { rememberStudy(current_); });
}

void MainWindow::buildHelpMenu() {
    QMenu* help = menuBar()->addMenu("&Help");
    QAction* keys = help->addAction("&Keyboard and Mouse...", this, [this] {
        QDialog dialog(this);
        dialog.setWindowTitle("ClearView: keyboard and mouse");
        auto* table = new QTableWidget(0, 2, &dialog);
        table->setObjectName("shortcutTable");
        table->setHorizontalHeaderLabels({"Key or mouse", "Does"});
        table->verticalHeader()->hide();
        table->setEditTriggers(QAbstractItemView::NoEditTriggers);
        const std::pair<const char*, const char*> mouse[] = {
            {"Mouse over the 3D view",
             "the hotspot follows the cursor; the readout shows the "
             "surfaces and distances under it"},
            {"Click in the 3D view", "pins the hotspot there, or releases it"},
            {"Left drag", "rotates the view about the study"},
            {"Middle drag, Shift+left drag", "pans"},
            {"Wheel", "zooms"},
            {"Ctrl+wheel", "the hotspot's radius"},
            {"Click in a slice view", "puts the focus point there (the 3D hotspot follows)"},
            {"Right drag in a slice view", "window (left-right) and level (up-down)"},
            {"Wheel, Up/Down, Page Up/Page Down in a slice view", "the next or previous slice"},
            {"Ctrl+wheel in a slice view", "zooms about the cursor"},
            {"Middle drag, Shift+left drag in a slice view", "pans"},
            {"Double click in a slice view", "resets its zoom and pan (closes a polygon ROI)"},
            {"Mouse over a slice view",
             "HU of the voxel there, LPS mm, voxel index and slice number (its corner and the "
             "status bar)"},
            {"Drag a measurement or its handles", "moves it or its point (the figures follow)"},
            {"Delete in a slice view", "deletes the selected measurement"},
            {"Esc, Enter in a slice view", "drops, or closes, the polygon being drawn"}};
        for (const auto& [what, does] : mouse) {
            const int row = table->rowCount();
            table->insertRow(row);
            table->setItem(row, 0, new QTableWidgetItem(what));
            table->setItem(row, 1, new QTableWidgetItem(does));
        }
        for (QAction* a : menuBar()->actions())
            if (a->menu())
                addShortcutRows(table, a->menu(), a->text().remove('&') + " > ");
        table->resizeColumnsToContents();
        table->horizontalHeader()->setStretchLastSection(true);
        auto* buttons = new QDialogButtonBox(QDialogButtonBox::Close, &dialog);
        connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
        auto* layout = new QVBoxLayout(&dialog);
        layout->addWidget(table);
        layout->addWidget(buttons);
        dialog.resize(760, 620);
        dialog.exec();
    });
    keys->setShortcut(QKeySequence::HelpContents);
    help->addAction("&About ClearView", this, [this] {
        QMessageBox::about(
            this, "About ClearView",
            "<b>ClearView</b> " CLEARVIEW_VERSION
            "<p>Focus+context views of CT studies after Kr&uuml;ger, Schneider and Westermann, "
            "<i>ClearView: An Interactive Context Preserving Hotspot Visualization Technique</i>, "
            "IEEE Visualization 2006.</p><p><b>For research and teaching. ClearView is not a "
            "medical device and is not for diagnosis</b>: check every measurement against the "
            "slices.</p><p>ClearView's code is under the BSD 3-Clause licence (LICENSE); the "
            "bundled samples keep their own licences.</p>");
    });
}

}  // namespace clearview::app
