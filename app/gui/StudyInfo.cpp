#include "app/gui/StudyInfo.h"

#include <QDialogButtonBox>
#include <QTextBrowser>
#include <QVBoxLayout>

#include "app/common/InfoReport.h"
#include "io/SeriesSummary.h"

namespace clearview::app {

namespace {

QString row(const QString& key, const QString& value) {
    return "<tr><th align=left>" + key.toHtmlEscaped() + "</th><td>" + value.toHtmlEscaped() +
           "</td></tr>";
}

QString numbers(const nlohmann::ordered_json& a, int decimals, const QString& sep) {
    QStringList parts;
    for (const auto& x : a)
        parts << QString::number(x.get<double>(), 'f', decimals);
    return parts.join(sep);
}

}  // namespace

QString studyInformationHtml(const Study& study) {
    const auto info = infoReport(study, {});
    const StudyInfo& s = study.volume.study;
    QString name = QString::fromStdString(s.patientName);
    name.replace('^', ' ');
    QString html = "<table cellspacing=4>";
    html += row("Patient", name.simplified());
    html += row("Patient ID", QString::fromStdString(s.patientId));
    html += row("Study",
                QString::fromStdString(s.studyDescription +
                                       (s.studyDate.empty() ? "" : "  (" + s.studyDate + ")")));
    const bool dicom = !s.modality.empty();  // a volume file says none of the acquisition
    if (dicom) {
        const QString number = s.seriesNumber
                                   ? QString::fromStdString(io::seriesNumberText(s.seriesNumber))
                                   : QString("(no number in the file)");
        html += row("Series", s.seriesDescription.empty()
                                  ? number + "  (no description in the file)"
                                  : number + "  " + QString::fromStdString(s.seriesDescription));
    } else {
        html += row("Series", "none: a volume file, not a DICOM series");
    }
    html += row("Modality", QString::fromStdString(info["modality"].get<std::string>()));
    if (dicom) {
        const QString absent = "not given in the file";
        auto text = [&](const std::string& v) {
            return v.empty() ? absent : QString::fromStdString(v);
        };
        // Values that differ between the slices are each listed (tube current modulation; a
        // series of mixed thicknesses).
        auto values = [&](const std::vector<double>& v, const QString& unit, int decimals) {
            if (v.empty())
                return QString(absent);  // a copy: the lambda returns by value
            if (v.size() == 1)
                return QString::number(v[0], 'f', decimals) + unit;
            if (v.size() <= 4) {
                QStringList parts;
                for (double x : v)
                    parts << QString::number(x, 'f', decimals);
                return parts.join(", ") + unit + " (differs between slices)";
            }
            return QString("%1 to %2%3 (differs between slices)")
                .arg(v.front(), 0, 'f', decimals)
                .arg(v.back(), 0, 'f', decimals)
                .arg(unit);
        };
        html += row("Slice thickness", values(s.sliceThicknessesMm, " mm", 2));
        html += row("Kernel (Convolution Kernel)", text(s.kernel));
        html += row("kVp", text(s.kvp));
        html += row("mA (X-Ray Tube Current)", values(s.tubeCurrentsMa, " mA", 0));
        html += row("Patient position", text(s.patientPosition));
    }
    html += row("Source", QString::fromStdString(s.sourcePath));
    html += row("Voxels", numbers(info["dims"], 0, " × "));
    html += row("Spacing (mm)", numbers(info["spacing"], 4, " × "));
    html += row("Origin (LPS mm)", numbers(info["origin"], 2, ", "));
    html += row("Direction (rows of D)", numbers(info["direction"], 4, "  "));
    html += row("Slices (files)", QString::number(info["slices"].get<int>()));
    html += row("Values", QString("%1 to %2%3")
                              .arg(info["min"].get<int>())
                              .arg(info["max"].get<int>())
                              .arg(showsHounsfield(study.volume)    ? " HU"
                                   : study.volume.values.hounsfield ? ""
                                                                    : " (not Hounsfield units)"));
    html += row("Orientation", study.volume.orientationKnown
                                   ? QString("as the file gives it")
                                   : QString("unknown: the file gives none (L, P, S assumed; "
                                             "no orientation letters)"));
    QStringList gaps;
    for (const auto& g : info["gaps_mm"])
        gaps << QString("%1 to %2 mm")
                    .arg(g[0].get<double>(), 0, 'f', 1)
                    .arg(g[1].get<double>(), 0, 'f', 1);
    if (!gaps.isEmpty())
        html += row("No data (no slices)", gaps.join(", "));
    html += row("Series UID", QString::fromStdString(info["series_uid"].get<std::string>()));
    html += row("Study UID", QString::fromStdString(info["study_uid"].get<std::string>()));
    html += "</table>";
    if (!info["reconstructions"].empty()) {
        html += "<h4>Reconstructed, not as read</h4><ul>";
        for (const auto& r : info["reconstructions"])
            html += "<li>" + QString::fromStdString(r.get<std::string>()).toHtmlEscaped() + "</li>";
        html += "</ul>";
    }
    if (!info["warnings"].empty()) {
        html += "<h4>Notices</h4><ul>";
        for (const auto& w : info["warnings"])
            html += "<li>" + QString::fromStdString(w.get<std::string>()).toHtmlEscaped() + "</li>";
        html += "</ul>";
    }
    if (info.contains("labels")) {
        html +=
            "<h4>Segments</h4><table cellspacing=4><tr><th>Label</th><th>Name</th><th>Voxels</th>"
            "<th>Centroid (LPS mm)</th></tr>";
        for (const auto& l : info["labels"])
            html += "<tr><td>" + QString::number(l["value"].get<int>()) + "</td><td>" +
                    QString::fromStdString(l["name"].get<std::string>()).toHtmlEscaped() +
                    "</td><td>" + QString::number(l["voxels"].get<std::size_t>()) + "</td><td>" +
                    numbers(l["centroid_lps"], 1, ", ") + "</td></tr>";
        html += "</table>";
    }
    return html;
}

StudyInfoDialog::StudyInfoDialog(const Study& study, QWidget* parent) : QDialog(parent) {
    setWindowTitle("Study information");
    auto* text = new QTextBrowser(this);
    text->setObjectName("studyInformation");
    text->setHtml(studyInformationHtml(study));
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Close, this);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    auto* layout = new QVBoxLayout(this);
    layout->addWidget(text);
    layout->addWidget(buttons);
    resize(720, 560);
}

}  // namespace clearview::app
