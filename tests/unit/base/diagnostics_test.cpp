#include "iface/base/diagnostics.h"

#include <gtest/gtest.h>

namespace iface {
namespace {

TEST(Diagnostics, FormatsFileLineColumn) {
  FileId f = internFileName("dir/a.wrl");
  Diagnostic d{Severity::kError, SourceLoc{f, 12, 7}, "unknown node type 'Foo'"};
  EXPECT_EQ(formatDiagnostic(d), "dir/a.wrl:12:7: error: unknown node type 'Foo'");
  d.severity = Severity::kWarning;
  EXPECT_EQ(formatDiagnostic(d), "dir/a.wrl:12:7: warning: unknown node type 'Foo'");
}

TEST(Diagnostics, FileWithoutPosition) {
  Diagnostic d{Severity::kError, SourceLoc{internFileName("b.wrl"), 0, 0}, "cannot read file"};
  EXPECT_EQ(formatDiagnostic(d), "b.wrl: error: cannot read file");
}

TEST(Diagnostics, InterningIsStable) {
  FileId a = internFileName("same.wrl");
  FileId b = internFileName("same.wrl");
  EXPECT_EQ(a, b);
  EXPECT_EQ(fileName(a), "same.wrl");
  EXPECT_NE(internFileName("other.wrl"), a);
}

TEST(Diagnostics, ErrorLimitStopsRecordingButCounts) {
  DiagnosticSink sink;
  sink.setErrorLimit(3);
  for (int i = 0; i < 10; ++i) sink.error(SourceLoc{0, 1, 1}, "e");
  EXPECT_EQ(sink.errorCount(), 10u);
  EXPECT_TRUE(sink.tooManyErrors());
  // 3 errors and the "too many errors" note.
  EXPECT_EQ(sink.diagnostics().size(), 4u);
}

}  // namespace
}  // namespace iface
