#pragma once
/// Static, self-contained HTML reports: a title, plain-text summary, metric tables and an image
/// gallery, in one index.html with inline CSS, no scripts and no external resources, readable on a
/// phone and on a desktop. Images are referenced by paths relative to the page.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "s2g/core/status.h"

namespace s2g::reports {

/// A table of already formatted cells. Cells that look like numbers are right-aligned.
struct ReportTable {
  std::vector<std::string> columns;            ///< header cells
  std::vector<std::vector<std::string>> rows;  ///< each row has columns.size() cells
};

/// One image of the gallery.
struct GalleryEntry {
  std::string image;    ///< path relative to the page's directory, '/'-separated (e.g. "img/a.png")
  std::string caption;  ///< plain text
};

/// The content of a report page. All text is plain text; it is HTML-escaped when written.
struct Report {
  std::string title;
  std::string summary;                                      ///< paragraphs separated by blank lines
  std::vector<std::pair<std::string, ReportTable>> tables;  ///< (heading, table), in order
  std::vector<GalleryEntry> gallery;
};

/// Escapes & < > " ' for HTML text and attribute values.
std::string HtmlEscape(const std::string& text);

/// The page for `report` as a string (deterministic: no dates, no absolute paths). Throws
/// core::Error when a table row has the wrong number of cells or an image path is not a plain
/// relative path (absolute, a URL, containing "..", a backslash, or empty).
std::string RenderHtml(const Report& report);

/// Writes RenderHtml(report) to `index_html` atomically, after checking that every gallery image
/// exists relative to the page's directory. Returns a failure naming the missing image (nothing is
/// written then). Throws as RenderHtml does.
core::Status WriteHtmlReport(const std::filesystem::path& index_html, const Report& report);

}  // namespace s2g::reports
