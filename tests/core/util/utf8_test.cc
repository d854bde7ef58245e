// IsPrintableUtf8: what a string option may hold (see utf8.h).
#include "core/util/utf8.h"

#include <gtest/gtest.h>

#include <string>

namespace scat {
namespace {

TEST(Utf8Test, AcceptsPrintableTextInEveryLength) {
  EXPECT_TRUE(IsPrintableUtf8(""));
  EXPECT_TRUE(IsPrintableUtf8("runs/train 0,-1,1,s"));
  EXPECT_TRUE(IsPrintableUtf8("d\xc3\xa9j\xc3\xa0"));             // 2-byte forms
  EXPECT_TRUE(IsPrintableUtf8("\xe2\x82\xac 5"));                  // U+20AC
  EXPECT_TRUE(IsPrintableUtf8("\xf0\x9f\x9a\x97"));                // U+1F697
  EXPECT_TRUE(IsPrintableUtf8("\xf4\x8f\xbf\xbf"));                // U+10FFFF
}

TEST(Utf8Test, RefusesMalformedTextAndControlCharacters) {
  EXPECT_FALSE(IsPrintableUtf8("trao\x99ut"));                     // a lone continuation byte
  EXPECT_FALSE(IsPrintableUtf8("a\x10" "b"));                      // C0 control
  EXPECT_FALSE(IsPrintableUtf8("a\x7f"));                          // DEL
  EXPECT_FALSE(IsPrintableUtf8(std::string("a\0b", 3)));           // NUL
  EXPECT_FALSE(IsPrintableUtf8("\xc3"));                           // truncated 2-byte form
  EXPECT_FALSE(IsPrintableUtf8("\xe2\x82"));                       // truncated 3-byte form
  EXPECT_FALSE(IsPrintableUtf8("\xc0\xaf"));                       // overlong '/'
  EXPECT_FALSE(IsPrintableUtf8("\xed\xa0\x80"));                   // surrogate U+D800
  EXPECT_FALSE(IsPrintableUtf8("\xf4\x90\x80\x80"));               // above U+10FFFF
  EXPECT_FALSE(IsPrintableUtf8("\xf8\x88\x80\x80\x80"));           // 5-byte form
}

}  // namespace
}  // namespace scat
