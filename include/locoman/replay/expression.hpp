#pragma once
/// @file
/// The replay debugger's expression language (`break when`, `break while`):
///
///   expr    := or
///   or      := and ('||' and)*
///   and     := not ('&&' not)*
///   not     := '!' not | compare
///   compare := sum (('<' | '<=' | '>' | '>=' | '==' | '!=') sum)?
///   sum     := product (('+' | '-') product)*
///   product := unary (('*' | '/') unary)*
///   unary   := '-' unary | primary
///   primary := NUMBER | 'true' | 'false' | 'abs' '(' expr ')' | '(' expr ')' | PATH | NAME
///
/// PATH is a field of the records as the debugger names it (in.*, out.*,
/// state.*, aliases, short forms: the context resolves it); NAME is a value's
/// name compared with a path (`state.mission.stop_reason == fall_pitch`,
/// `phase == lift`, `mpc.status != ok`), read by the context for that path.
/// Booleans are 1 and 0; && || ! treat any non-zero value as true. Every
/// value is a double. A path that has no value at a cycle (an element of a
/// list that is shorter then) makes the expression unknown there, which a
/// breakpoint takes as false.
///
/// Errors name the column (1-based) of the text where they were found:
/// "expected ')' at column 14", "no field 'pich' at column 1".

#include <functional>
#include <string>
#include <vector>

namespace locoman::replay {

/// What the parser asks of the debugger.
struct ExpressionContext {
  /// The full path a user's path stands for; empty if there is no such field.
  std::function<std::string(const std::string& path)> resolve;
  /// The value a name stands for when compared with the field at `full`; false: no such name.
  std::function<bool(const std::string& full, const std::string& name, double& value)> name_value;
};

class Expression {
 public:
  /// Parses `text`; throws Error naming the column where it fails.
  static Expression parse(const std::string& text, const ExpressionContext& context);
  /// The value with each path's value from `lookup` (false: the path has no value now).
  /// False: the expression is unknown at this cycle (a path had no value).
  bool evaluate(const std::function<bool(const std::string& full, double& value)>& lookup, double& value) const;
  /// The expression as parsed, paths in full ("in.base.rpy_rad[1] > 0.3 && abs(x) < 2").
  std::string text() const;
  /// Every full path the expression reads, once each.
  std::vector<std::string> paths() const;

 private:
  struct Node {
    enum class Kind { kNumber, kPath, kName, kUnary, kBinary, kAbs } kind = Kind::kNumber;
    std::string op;    ///< kUnary, kBinary: the operator
    std::string text;  ///< kPath: the full path; kName: the name; kNumber: as written
    double number = 0.0;
    int a = -1, b = -1;  ///< operands (indices into nodes_)
    bool parenthesised = false;
    int column = 0;  ///< where it starts in the text (1-based)
  };
  friend class ExpressionParser;
  bool eval(int n, const std::function<bool(const std::string&, double&)>& lookup, double& value) const;
  std::string render(int n) const;

  std::vector<Node> nodes_;
  int root_ = -1;
};

}  // namespace locoman::replay
