// The thesis's Arduino motor and encoder protocol (Appendix E.1), and quadrature decoding
// of the encoder levels it prints (Appendix D.10).
//
// The firmware, on the serial line at 9600 baud:
//   receives '0'..'9'  speed digit d: analogWrite(pin 3, d*28+3), then prints 2000 lines
//                      "encA,encB\r\n" (the raw levels of encoder channels A and B, read
//                      once per line), then analogWrite(pin 3, 0): the motor runs for one
//                      burst of 2000 samples (10.4 s at 9600 baud) and stops. Bytes that
//                      arrive during a burst wait in the board's receive buffer.
//   receives 'a'       direction pin HIGH: anticlockwise
//   receives 'c'       direction pin LOW: clockwise (the state after reset)
// The PWM drives the MD10C motor driver from its 6.03 V supply (section 5.6.2), so digit d
// gives 6.03 V * (d*28+3)/255 at the motor: 0.071 V for 0 up to 6.03 V for 9. (Section
// 5.6.2 quotes 0.67 V steps, 6.03 V * d/9; the firmware's mapping is 0.03-0.07 V above.)
//
// Quadrature decoding of the level samples: forward is A leading B, the levels stepping
// (A,B) = 00 -> 10 -> 11 -> 01 -> 00. X4 counts every change of A or B (+1 forward, -1
// back); X2, as Appendix D.10 configures the NI counter, counts the rising and falling
// edges of A alone, the direction from B. Two samples whose A and B both differ skipped a
// state (the wheel moved more than a quarter period between two lines): the direction is
// unknown, nothing is counted and the skip is reported. Decoding is exact while the
// levels change at most one step per line: at 9600 baud that is 192 steps per second.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace tipcast::devices {

/// Encoder levels of one line.
struct EncoderLevels {
  bool a = false, b = false;
};

/// Parses one line the firmware printed ("encA,encB", the line end already removed;
/// a trailing '\r' and surrounding blanks are tolerated). Nothing for garbage.
std::optional<EncoderLevels> parse_encoder_line(std::string_view line);

/// Splits the serial byte stream into lines at '\n' (the firmware ends them "\r\n"), keeping
/// at most `max_line` bytes of each: a longer line is garbage and is reported as overlong
/// (its first bytes are kept, for showing), so a stream without line ends cannot grow it.
class LineSplitter {
 public:
  explicit LineSplitter(std::size_t max_line = 64) : max_line_(max_line) {}

  /// Feeds one chunk. For every line it completes, calls on_line(text, overlong, end):
  /// the line's first max_line bytes without the '\n', whether it was longer, and the index
  /// of its '\n' in `bytes`.
  template <class OnLine>
  void feed(std::span<const std::uint8_t> bytes, OnLine&& on_line) {
    for (std::size_t i = 0; i < bytes.size(); ++i) {
      const char c = static_cast<char>(bytes[i]);
      if (c != '\n') {
        if (partial_.size() < max_line_) {
          partial_.push_back(c);
        } else {
          overlong_ = true;
        }
        continue;
      }
      on_line(std::string_view(partial_), overlong_, i);
      partial_.clear();
      overlong_ = false;
    }
  }
  /// Drops a partial line (after a reconnect).
  void reset() {
    partial_.clear();
    overlong_ = false;
  }
  /// Bytes of the unfinished line held (at most max_line).
  std::size_t pending() const { return partial_.size(); }

 private:
  std::size_t max_line_;
  std::string partial_;
  bool overlong_ = false;
};

/// The PWM duty the firmware writes for a speed digit (0..9): d*28+3 of 255.
int arduino_pwm(int digit);

/// The motor voltage a speed digit gives from the driver's supply voltage.
double arduino_digit_voltage(int digit, double supply);

/// The digit whose voltage is nearest |voltage| (0 for 0).
int arduino_digit_for(double voltage, double supply);

enum class Decoding : std::uint8_t { x2, x4 };

/// Turns successive level samples into a signed count.
class QuadratureDecoder {
 public:
  explicit QuadratureDecoder(Decoding decoding = Decoding::x2) : decoding_(decoding) {}

  enum class Step : std::uint8_t { first, none, counted, skipped };
  /// Feeds one sample; returns what it did to the count.
  Step feed(EncoderLevels levels);

  std::int64_t count() const { return count_; }
  std::uint64_t skipped() const { return skipped_; }
  /// Forgets the last levels (after a reconnect): the next sample only sets the state.
  void resync() { have_last_ = false; }

 private:
  Decoding decoding_;
  bool have_last_ = false;
  EncoderLevels last_{};
  std::int64_t count_ = 0;
  std::uint64_t skipped_ = 0;
};

}  // namespace tipcast::devices
