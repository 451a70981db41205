// core/shell_words.h: the words a shell would split a farm's --program into, and the command
// lines written into job scripts read back as the same words.

#include "core/shell_words.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace glovebake {
namespace {

using Words = std::vector<std::string>;

TEST(ShellWords, SplitsAsAShellDoes) {
  EXPECT_EQ(split_shell_words("  /usr/bin/apptainer  exec\t/i.sif glovebake "),
            (Words{"/usr/bin/apptainer", "exec", "/i.sif", "glovebake"}));
  EXPECT_EQ(split_shell_words("'/a b/c' \"d e\" f\\ g h'i'\"j\""),
            (Words{"/a b/c", "d e", "f g", "hij"}));
  EXPECT_EQ(split_shell_words(R"("a\"b\\c\d" '\n')"), (Words{"a\"b\\c\\d", "\\n"}));
  EXPECT_EQ(split_shell_words("''"), (Words{""}));
  EXPECT_EQ(split_shell_words(" "), Words{});
  for (const char* unclosed : {"'a", "\"a", "a\\", "a \"b\\\""}) {
    SCOPED_TRACE(unclosed);
    EXPECT_FALSE(split_shell_words(unclosed).has_value());
  }
}

TEST(ShellWords, ACommandLineReadsBackAsItsWords) {
  const Words argv = {"/opt/glove bake/bin/glovebake", "batch", "it's", "", "a\"b", "$HOME", "\\"};
  EXPECT_EQ(split_shell_words(shell_command(argv)), argv);
}

}  // namespace
}  // namespace glovebake
