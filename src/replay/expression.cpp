#include "locoman/replay/expression.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>

#include "locoman/core/error.hpp"

namespace locoman::replay {

namespace {

struct Token {
  enum class Kind { kEnd, kNumber, kIdent, kOp } kind = Kind::kEnd;
  std::string text;
  double number = 0.0;
  int column = 0;  ///< 1-based
};

std::string at(int column) { return " at column " + std::to_string(column); }

bool identStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
/// A path's characters: names, dots, indices ("outcomes[1].phase", a schema's "[*]").
bool identChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '[' || c == ']' || c == '*';
}

std::vector<Token> tokenize(const std::string& s) {
  std::vector<Token> out;
  std::size_t i = 0;
  while (true) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    Token t;
    t.column = static_cast<int>(i) + 1;
    if (i == s.size()) {
      out.push_back(t);
      return out;
    }
    const char c = s[i];
    if (std::isdigit(static_cast<unsigned char>(c)) ||
        (c == '.' && i + 1 < s.size() && std::isdigit(static_cast<unsigned char>(s[i + 1])))) {
      char* end = nullptr;
      t.number = std::strtod(s.c_str() + i, &end);
      const std::size_t n = static_cast<std::size_t>(end - (s.c_str() + i));
      if (i + n < s.size() && identStart(s[i + n]))
        throw Error("'" + s.substr(i, n + 1) + "...' is not a number" + at(t.column));
      t.kind = Token::Kind::kNumber;
      t.text = s.substr(i, n);
      i += n;
    } else if (identStart(c)) {
      std::size_t j = i;
      while (j < s.size() && identChar(s[j])) ++j;
      t.kind = Token::Kind::kIdent;
      t.text = s.substr(i, j - i);
      i = j;
    } else {
      static const char* const kOps[] = {"&&", "||", "<=", ">=", "==", "!=", "<", ">", "!", "+", "-", "*", "/", "(", ")"};
      for (const char* op : kOps) {
        const std::size_t n = std::char_traits<char>::length(op);
        if (s.compare(i, n, op) == 0) {
          t.kind = Token::Kind::kOp;
          t.text = op;
          break;
        }
      }
      if (t.kind != Token::Kind::kOp) {
        if (c == '=') throw Error("'=' is no operator" + at(t.column) + " (equality is '==')");
        if (c == '&') throw Error("'&' is no operator" + at(t.column) + " (and is '&&')");
        if (c == '|') throw Error("'|' is no operator" + at(t.column) + " (or is '||')");
        throw Error(std::string("unexpected '") + c + "'" + at(t.column));
      }
      i += t.text.size();
    }
    out.push_back(t);
  }
}

}  // namespace

/// Recursive descent over the tokens, one function per grammar rule (expression.hpp).
class ExpressionParser {
 public:
  ExpressionParser(const std::string& text, const ExpressionContext& context, Expression& e)
      : tokens_(tokenize(text)), ctx_(context), e_(e) {}

  void parse() {
    if (peek().kind == Token::Kind::kEnd) throw Error("an expression is missing" + at(peek().column));
    e_.root_ = orExpr();
    if (peek().kind != Token::Kind::kEnd) throw Error("unexpected '" + peek().text + "'" + at(peek().column));
    for (Expression::Node& n : e_.nodes_) {
      if (n.kind != Expression::Node::Kind::kName) continue;
      const std::string full = ctx_.resolve(n.text);
      if (full.empty()) throw Error("no field '" + n.text + "'" + at(n.column));
      n.kind = Expression::Node::Kind::kPath;
      n.text = full;
    }
  }

 private:
  using Node = Expression::Node;
  const Token& peek() const { return tokens_[pos_]; }
  bool isOp(const char* op) const { return peek().kind == Token::Kind::kOp && peek().text == op; }
  Token take() { return tokens_[pos_ < tokens_.size() - 1 ? pos_++ : pos_]; }

  int add(Node n) {
    e_.nodes_.push_back(std::move(n));
    return static_cast<int>(e_.nodes_.size()) - 1;
  }
  int binary(const std::string& op, int a, int b, int column) {
    Node n;
    n.kind = Node::Kind::kBinary;
    n.op = op;
    n.a = a;
    n.b = b;
    n.column = column;
    return add(n);
  }

  int orExpr() {
    int a = andExpr();
    while (isOp("||")) {
      const Token t = take();
      a = binary("||", a, andExpr(), t.column);
    }
    return a;
  }
  int andExpr() {
    int a = notExpr();
    while (isOp("&&")) {
      const Token t = take();
      a = binary("&&", a, notExpr(), t.column);
    }
    return a;
  }
  int notExpr() {
    if (isOp("!")) {
      const Token t = take();
      Node n;
      n.kind = Node::Kind::kUnary;
      n.op = "!";
      n.a = notExpr();
      n.column = t.column;
      return add(n);
    }
    return compare();
  }
  int compare() {
    const int a = sum();
    for (const char* op : {"<=", ">=", "==", "!=", "<", ">"}) {
      if (!isOp(op)) continue;
      const Token t = take();
      const int b = sum();
      nameAgainstPath(b, a);
      nameAgainstPath(a, b);
      return binary(op, a, b, t.column);
    }
    return a;
  }
  int sum() {
    int a = product();
    while (isOp("+") || isOp("-")) {
      const Token t = take();
      a = binary(t.text, a, product(), t.column);
    }
    return a;
  }
  int product() {
    int a = unary();
    while (isOp("*") || isOp("/")) {
      const Token t = take();
      a = binary(t.text, a, unary(), t.column);
    }
    return a;
  }
  int unary() {
    if (isOp("-")) {
      const Token t = take();
      Node n;
      n.kind = Node::Kind::kUnary;
      n.op = "-";
      n.a = unary();
      n.column = t.column;
      return add(n);
    }
    return primary();
  }
  int primary() {
    const Token t = take();
    Node n;
    n.column = t.column;
    switch (t.kind) {
      case Token::Kind::kEnd:
        throw Error("the expression ends where a value is expected" + at(t.column));
      case Token::Kind::kNumber:
        n.kind = Node::Kind::kNumber;
        n.number = t.number;
        n.text = t.text;
        return add(n);
      case Token::Kind::kOp:
        if (t.text == "(") {
          const int inner = orExpr();
          if (!isOp(")")) throw Error("expected ')'" + at(peek().column) + " (to close the '(' at column " +
                                      std::to_string(t.column) + ")");
          take();
          e_.nodes_[inner].parenthesised = true;
          return inner;
        }
        throw Error("unexpected '" + t.text + "'" + at(t.column) + " (a value is expected)");
      case Token::Kind::kIdent:
        break;
    }
    if (t.text == "true" || t.text == "false") {
      n.kind = Node::Kind::kNumber;
      n.number = t.text == "true" ? 1.0 : 0.0;
      n.text = t.text;
      return add(n);
    }
    if (t.text == "abs" && isOp("(")) {
      const Token open = take();
      n.kind = Node::Kind::kAbs;
      n.a = orExpr();
      if (!isOp(")")) throw Error("expected ')'" + at(peek().column) + " (to close abs( at column " +
                                  std::to_string(open.column) + ")");
      take();
      return add(n);
    }
    // A path or a value's name: which one is known once it is compared with something (compare()).
    n.kind = Node::Kind::kName;
    n.text = t.text;
    return add(n);
  }

  /// The full path node `n` stands for, or empty.
  std::string pathOf(int n) const {
    const Node& x = e_.nodes_[n];
    if (x.kind == Node::Kind::kPath) return x.text;
    if (x.kind == Node::Kind::kName) return ctx_.resolve(x.text);
    return {};
  }
  /// `name` compared with a path: the name of one of the path's values if it is one (an enum's,
  /// a phase's: tried before a path of that name, so `phase == stand` is the phase); else a path.
  void nameAgainstPath(int name, int path) {
    Node& x = e_.nodes_[name];
    if (x.kind != Node::Kind::kName) return;
    const std::string full = pathOf(path);
    if (full.empty()) return;
    double v = 0.0;
    if (ctx_.name_value(full, x.text, v)) {
      x.kind = Node::Kind::kNumber;
      x.number = v;
      return;
    }
    if (ctx_.resolve(x.text).empty())
      throw Error("cannot read '" + x.text + "' as a value of " + full + at(x.column));
  }

  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  const ExpressionContext& ctx_;
  Expression& e_;
};

Expression Expression::parse(const std::string& text, const ExpressionContext& context) {
  Expression e;
  ExpressionParser(text, context, e).parse();
  return e;
}

bool Expression::evaluate(const std::function<bool(const std::string&, double&)>& lookup, double& value) const {
  return root_ >= 0 && eval(root_, lookup, value);
}

bool Expression::eval(int i, const std::function<bool(const std::string&, double&)>& lookup, double& v) const {
  const Node& n = nodes_[i];
  switch (n.kind) {
    case Node::Kind::kNumber:
      v = n.number;
      return true;
    case Node::Kind::kName:  // resolved by the parser; never left
    case Node::Kind::kPath:
      return lookup(n.text, v);
    case Node::Kind::kAbs:
      if (!eval(n.a, lookup, v)) return false;
      v = std::fabs(v);
      return true;
    case Node::Kind::kUnary:
      if (!eval(n.a, lookup, v)) return false;
      v = n.op == "!" ? (v == 0.0 ? 1.0 : 0.0) : -v;
      return true;
    case Node::Kind::kBinary:
      break;
  }
  double a = 0.0, b = 0.0;
  if (!eval(n.a, lookup, a) || !eval(n.b, lookup, b)) return false;
  const std::string& op = n.op;
  if (op == "&&") v = (a != 0.0 && b != 0.0) ? 1.0 : 0.0;
  else if (op == "||") v = (a != 0.0 || b != 0.0) ? 1.0 : 0.0;
  else if (op == "<") v = a < b;
  else if (op == "<=") v = a <= b;
  else if (op == ">") v = a > b;
  else if (op == ">=") v = a >= b;
  else if (op == "==") v = a == b;
  else if (op == "!=") v = a != b;
  else if (op == "+") v = a + b;
  else if (op == "-") v = a - b;
  else if (op == "*") v = a * b;
  else v = a / b;  // "/": a division by zero is inf or nan, as in the controller's own arithmetic
  return true;
}

std::string Expression::text() const { return root_ >= 0 ? render(root_) : std::string(); }

std::string Expression::render(int i) const {
  const Node& n = nodes_[i];
  std::string s;
  switch (n.kind) {
    case Node::Kind::kNumber:
    case Node::Kind::kPath:
    case Node::Kind::kName:
      s = n.text;
      break;
    case Node::Kind::kAbs:
      s = "abs(" + render(n.a) + ")";
      break;
    case Node::Kind::kUnary:
      s = n.op + render(n.a);
      break;
    case Node::Kind::kBinary:
      s = render(n.a) + " " + n.op + " " + render(n.b);
      break;
  }
  return n.parenthesised ? "(" + s + ")" : s;
}

std::vector<std::string> Expression::paths() const {
  std::vector<std::string> out;
  for (const Node& n : nodes_) {
    if (n.kind != Node::Kind::kPath) continue;
    bool seen = false;
    for (const std::string& p : out) seen = seen || p == n.text;
    if (!seen) out.push_back(n.text);
  }
  return out;
}

}  // namespace locoman::replay
