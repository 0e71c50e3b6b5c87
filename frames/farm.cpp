#include "feathers/frames/farm.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "feathers/core/input_error.h"
#include "feathers/frames/shading_passes.h"
#include "feathers/io/frame_range.h"
#include "feathers/io/output_file.h"

extern char** environ;

namespace feathers {
FEATHERS_NAMESPACE_BEGIN

namespace {

FarmArg text(const std::string& s) {
  return {FarmPart{FarmToken::kText, s}};
}

/// Appends text to an argument, to its last part when that is text too.
void add_text(FarmArg& a, const std::string& s) {
  if (s.empty()) return;
  if (!a.empty() && a.back().token == FarmToken::kText)
    a.back().text += s;
  else
    a.push_back({FarmToken::kText, s});
}

/// An argument of text around one token: prefix, token, suffix.
FarmArg around(const std::string& prefix, FarmToken token, const std::string& suffix) {
  FarmArg a;
  add_text(a, prefix);
  a.push_back({token, {}});
  add_text(a, suffix);
  return a;
}

bool absolute_path(const std::string& p) {
  return !p.empty() && p[0] == '/';
}

void require_absolute(const std::string& path, const std::string& what) {
  if (!absolute_path(path))
    throw InputError("farm job: " + what + " must be an absolute path: '" + path + "'");
}

/// The frames of `frames` split in runs of `chunk`.
std::vector<std::vector<int>> chunks_of(const std::vector<int>& frames, std::size_t chunk) {
  std::vector<std::vector<int>> out;
  for (std::size_t i = 0; i < frames.size(); i += chunk)
    out.emplace_back(frames.begin() + std::ptrdiff_t(i),
                     frames.begin() + std::ptrdiff_t(std::min(frames.size(), i + chunk)));
  return out;
}

std::vector<std::vector<int>> one_each(const std::vector<int>& frames) {
  std::vector<std::vector<int>> out;
  for (int f : frames) out.push_back({f});
  return out;
}

/// ribgen's flags for the frames' options, as a chunk passes them on.
void add_option_flags(std::vector<FarmArg>& cmd, const RibgenOptions& o, int threads) {
  const auto flag = [&](const char* name) { cmd.push_back(text(name)); };
  const auto value = [&](const char* name, const std::string& v) {
    if (v.empty()) return;
    flag(name);
    cmd.push_back(text(v));
  };
  if (o.dso != RibgenOptions().dso) value("--dso", o.dso);
  if (o.call == RibgenOptions::Call::kProcedural2) flag("--procedural2");
  if (o.call == RibgenOptions::Call::kProcedural2 && o.procedural2_dso_bound)
    value("--procedural2-bound", "dso");
  if (o.call == RibgenOptions::Call::kRunProgram) flag("--runprogram");
  value("--procedural-searchpath", o.procedural_searchpath);
  value("--archive-searchpath", o.archive_searchpath);
  if (o.archives_only) flag("--archives-only");
  if (o.bake) flag("--bake");
  value("--shading", o.shading_mode);
  value("--renderer", o.renderer);
  if (o.shadows) flag("--shadows");
  if (o.deep_shadows) flag("--deep-shadows");
  value("--shadow-folder", o.shadow_folder);
  value("--shader-searchpath", o.shader_searchpath);
  if (o.rib_format != RibFormat::kAscii) value("--rib-format", rib_format_name(o.rib_format));
  if (o.rib_compression != RibCompression::kNone)
    value("--rib-compression", rib_compression_name(o.rib_compression));
  if (threads > 0) value("--threads", std::to_string(threads));
}

/// The user's render command on a file: the program found, every "%s" of
/// every word replaced by the file's path (out_dir/stem.<frame>.suffix).
std::vector<FarmArg> render_command(const std::vector<std::string>& words, const std::string& stem,
                                    const std::string& suffix) {
  std::vector<FarmArg> cmd;
  for (const std::string& w : words) {
    FarmArg a;
    std::size_t from = 0;
    for (std::size_t p = w.find("%s"); p != std::string::npos; p = w.find("%s", from)) {
      add_text(a, w.substr(from, p - from) + stem);
      a.push_back({FarmToken::kFrame, {}});
      add_text(a, suffix);
      from = p + 2;
    }
    add_text(a, w.substr(from));
    if (a.empty()) a.push_back({FarmToken::kText, {}});
    cmd.push_back(std::move(a));
  }
  return cmd;
}

bool name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-' || c == '.';
}

// ---------------------------------------------------------------------------
// Quoting for each language

/// A word for POSIX sh: as is when it needs no quotes, else single-quoted.
std::string sh_word(const std::string& s) {
  bool plain = !s.empty() && s[0] != '#';
  for (char c : s) plain = plain && (name_char(c) || (c != 0 && std::strchr("/:=,@+%#", c)));
  if (plain) return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// A Tcl word in braces when they balance and no backslash ends it, else
/// with every special character escaped.
std::string tcl_word(const std::string& s) {
  int depth = 0;
  bool braces = true;
  for (char c : s) {
    if (c == '{') ++depth;
    if (c == '}' && --depth < 0) braces = false;
    if (c == '\\') braces = false;
  }
  if (braces && depth == 0) return "{" + s + "}";
  std::string out;
  for (char c : s) {
    if (c != 0 && std::strchr("{}[]$\"\\; \t", c)) out += '\\';
    out += c == '\n' ? std::string("\\n") : std::string(1, c);
  }
  return out;
}

std::string xml_text(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

/// A stage's command for one task's frames, as sh words.
std::string sh_command(const FarmStage& stage, const std::vector<int>& frames) {
  std::string out;
  for (const FarmArg& a : stage.command)
    out += (out.empty() ? "" : " ") + sh_word(expand(a, frames));
  return out;
}

/// A shell variable's name for a stage (and a chunk).
std::string sh_var(const FarmStage& stage) {
  std::string v;
  for (char c : stage.name) v += name_char(c) && c != '-' && c != '.' ? c : '_';
  return v;
}

// ---------------------------------------------------------------------------
// Slurm

/// Whether each task of the stage holds one frame (and so goes with the
/// chunk holding it).
bool per_frame(const FarmStage& s) {
  return std::all_of(s.tasks.begin(), s.tasks.end(), [](const auto& t) { return t.size() == 1; }) &&
         std::any_of(s.depends.begin(), s.depends.end(),
                     [](const FarmDependency& d) { return d.per_frame; });
}

/// The batch script of a job array: the stage's task tasks[i] for the
/// array index indices[i].
std::string array_script(const FarmStage& stage, const std::vector<std::size_t>& tasks,
                         const std::vector<std::size_t>& indices) {
  std::ostringstream s;
  s << "#!/bin/sh\ncase \"$SLURM_ARRAY_TASK_ID\" in\n";
  for (std::size_t i = 0; i < tasks.size(); ++i)
    s << "  " << indices[i] << ") exec " << sh_command(stage, stage.tasks[tasks[i]]) << " ;;\n";
  s << "esac\necho \"no task $SLURM_ARRAY_TASK_ID in this array\" >&2\nexit 1\n";
  return s.str();
}

/// first, first + 1, ..: n array indices.
std::vector<std::size_t> indices(std::size_t n, std::size_t first) {
  std::vector<std::size_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = first + i;
  return v;
}

std::string slurm_text(const FarmJob& job) {
  const FarmStage* generate = job.stage("generate");
  if (!generate) throw InputError("farm job: no generate stage");
  const std::size_t n = generate->tasks.size();
  std::ostringstream s;
  s << "#!/bin/sh\n"
    << "# Slurm job " << job.name << ", written by ribgen: frames " << frame_range_text(job.frames)
    << " in " << n << " chunk" << (n == 1 ? "" : "s") << " of " << job.chunk << " (docs/farm.md).\n"
    << "#   sh " << farm_job_file(job, FarmEngine::kSlurm) << "\n"
    << "# submits the whole job and prints each submission's job id;\n"
    << "#   sh " << farm_job_file(job, FarmEngine::kSlurm) << " CHUNK...\n"
    << "# submits only those chunks (1 to " << n << ") and the tasks after them, from the states\n"
    << "# the simulation saved (to complete a job where a chunk failed).\n"
    << "set -eu\n"
    << "all='";
  for (std::size_t c = 1; c <= n; ++c) s << (c > 1 ? " " : "") << c;
  s << "'\nchunks=${*:-$all}\n"
    << "for c in $chunks; do\n"
    << "  case \" $all \" in *\" $c \"*) ;; *) echo \"$0: no chunk '$c' (1 to " << n
    << ")\" >&2; exit 2 ;; esac\n"
    << "done\n"
    << "selected() { case \" $chunks \" in *\" $1 \"*) return 0 ;; esac; return 1; }\n"
    << "logs=" << sh_word(job.out_dir + "/" + job.name + ".logs") << "\n"
    << "mkdir -p \"$logs\"\n"
    << "submit() {  # prints the job id of sbatch's submission\n"
    << "  id=$(sbatch --parsable --kill-on-invalid-dep=yes --chdir=" << sh_word(job.working_folder)
    << " \"$@\")\n"
    << "  echo \"${id%%;*}\"\n"
    << "}\n";
  // The dependency of a submission: whole stages by their job id, per-frame
  // ones on the chunk's task (generate) or the chunk's array of the same
  // frames (aftercorr).
  const auto dependency = [&](const FarmStage& st, const std::string& chunk) {
    std::string deps;
    for (const FarmDependency& d : st.depends) {
      const FarmStage& on = job.stages[d.stage];
      std::string one;
      if (!d.per_frame)
        one = "afterok:$" + sh_var(on);
      else if (&on == generate)
        one = "afterok:${" + sh_var(on) + "}_" + chunk;
      else
        one = "aftercorr:$" + sh_var(on) + "_" + chunk;
      deps += (deps.empty() ? "" : ",") + one;
    }
    return deps;
  };
  for (const FarmStage& st : job.stages) {
    const std::string var = sh_var(st);
    const std::string name = sh_word(job.name + "." + st.name);
    s << "\n# " << st.name << "\n";
    if (per_frame(st)) {
      for (std::size_t c = 0; c < n; ++c) {
        std::vector<std::size_t> tasks;
        for (std::size_t t = 0; t < st.tasks.size(); ++t)
          if (task_holding(*generate, st.tasks[t][0]) == c) tasks.push_back(t);
        if (tasks.empty()) continue;
        const std::string chunk = std::to_string(c + 1);
        const std::string deps = dependency(st, chunk);
        s << "if selected " << chunk << "; then\n"
          << "  " << var << "_" << chunk << "=$(submit --job-name=" << name << " --array=0-"
          << tasks.size() - 1 << (deps.empty() ? "" : " --dependency=" + deps)
          << " --output=\"$logs/" << st.name << "_" << chunk << "_%a.log\" <<'EOF'\n"
          << array_script(st, tasks, indices(tasks.size(), 0)) << "EOF\n"
          << ")\n"
          << "  echo \"" << st.name << " " << frame_range_text(generate->tasks[c]) << ": $" << var
          << "_" << chunk << "\"\n"
          << "fi\n";
      }
      continue;
    }
    std::vector<std::size_t> tasks(st.tasks.size());
    for (std::size_t t = 0; t < tasks.size(); ++t) tasks[t] = t;
    const std::string deps = dependency(st, "");
    const bool array = &st == generate;
    if (array) {
      s << "array=$(echo $chunks | tr ' ' ,)\n";
    } else {
      // A stage before the chunks runs only with the whole job.
      s << "if [ \"$chunks\" = \"$all\" ]; then\n";
    }
    std::string deps_arg;
    if (!deps.empty() && array) {
      // The simulation's id exists only when it was submitted.
      s << "deps=\n";
      for (const FarmDependency& d : st.depends)
        s << "[ -n \"${" << sh_var(job.stages[d.stage])
          << ":-}\" ] && deps=\"${deps:+$deps,}afterok:$" << sh_var(job.stages[d.stage]) << "\"\n";
      deps_arg = " ${deps:+--dependency=$deps}";
    } else if (!deps.empty()) {
      deps_arg = " --dependency=" + deps;
    }
    s << (array ? "" : "  ") << var << "=$(submit --job-name=" << name
      << (array ? " --array=\"$array\"" : "") << deps_arg << " --output=\"$logs/" << st.name
      << (array ? "_%a" : "") << ".log\" <<'EOF'\n"
      << (array ? array_script(st, tasks, indices(tasks.size(), 1))
                : "#!/bin/sh\nexec " + sh_command(st, st.tasks[0]) + "\n")
      << "EOF\n"
      << ")\n"
      << (array ? "" : "  ") << "echo \"" << st.name << ": $" << var << "\"\n";
    if (!array) s << "fi\n";
  }
  return s.str();
}

// ---------------------------------------------------------------------------
// OpenCue

/// The OpenCue form of a stage's argument: tokens as OpenCue's frame tokens.
std::string cue_arg(const FarmArg& arg, const FarmJob& job) {
  const int step = job.frames.size() > 1 ? job.frames[1] - job.frames[0] : 1;
  std::string out;
  for (const FarmPart& p : arg) {
    if (p.token == FarmToken::kText)
      out += p.text;
    else if (p.token == FarmToken::kFrame)
      out += "#ZFRAME#";
    else
      out += "#FRAME_START#-#FRAME_END#" + (step > 1 ? "x" + std::to_string(step) : std::string());
  }
  return out;
}

std::string opencue_text(const FarmJob& job) {
  const struct {
    const char* field;
    const char* variable;
    const std::string& value;
  } header[] = {{"show", "SHOW", job.show}, {"shot", "SHOT", job.shot}, {"user", "USER", job.user}};
  for (const auto& h : header)
    if (h.value.empty())
      throw InputError(std::string("OpenCue: the job's ") + h.field + " is missing (--" + h.field +
                       " or $" + h.variable + ")");
  const std::vector<int>& f = job.frames;
  for (std::size_t i = 2; i < f.size(); ++i)
    if (f[i] - f[i - 1] != f[1] - f[0])
      throw InputError("OpenCue: frames '" + frame_range_text(f) +
                       "': a chunk's frames are #FRAME_START#-#FRAME_END#, so the range must be "
                       "one run, a-b or a-bxS");
  std::ostringstream s;
  s << "<?xml version=\"1.0\"?>\n"
    << "<!-- OpenCue job " << xml_text(job.name) << ", written by ribgen (docs/farm.md) -->\n"
    << "<!DOCTYPE spec SYSTEM \"cjsl-1.16.dtd\">\n"
    << "<spec>\n";
  if (!job.facility.empty()) s << "  <facility>" << xml_text(job.facility) << "</facility>\n";
  s << "  <show>" << xml_text(job.show) << "</show>\n"
    << "  <shot>" << xml_text(job.shot) << "</shot>\n"
    << "  <user>" << xml_text(job.user) << "</user>\n"
    << "  <job name=\"" << xml_text(job.name) << "\">\n"
    << "    <layers>\n";
  for (const FarmStage& st : job.stages) {
    std::string cmd;
    for (const FarmArg& a : st.command) {
      const std::string word = st.tasks.size() == 1 ? expand(a, st.tasks[0]) : cue_arg(a, job);
      cmd += (cmd.empty() ? "" : " ") + (word.find('#') == 0 ? word : sh_word(word));
    }
    std::size_t chunk = 1;
    for (const auto& t : st.tasks) chunk = std::max(chunk, t.size());
    s << "      <layer name=\"" << xml_text(st.name) << "\" type=\""
      << (st.render ? "Render" : "Util") << "\">\n"
      << "        <cmd>" << xml_text(cmd) << "</cmd>\n"
      << "        <range>" << frame_range_text(job.frames) << "</range>\n"
      << "        <chunk>" << (st.tasks.size() == 1 ? job.frames.size() : chunk) << "</chunk>\n"
      << "      </layer>\n";
  }
  s << "    </layers>\n"
    << "  </job>\n"
    << "  <depends>\n";
  for (const FarmStage& st : job.stages)
    for (const FarmDependency& d : st.depends)
      s << "    <depend type=\"" << (d.per_frame ? "FRAME_BY_FRAME" : "LAYER_ON_LAYER") << "\">\n"
        << "      <depjob>" << xml_text(job.name) << "</depjob>\n"
        << "      <deplayer>" << xml_text(st.name) << "</deplayer>\n"
        << "      <onjob>" << xml_text(job.name) << "</onjob>\n"
        << "      <onlayer>" << xml_text(job.stages[d.stage].name) << "</onlayer>\n"
        << "    </depend>\n";
  s << "  </depends>\n"
    << "</spec>\n";
  return s.str();
}

// ---------------------------------------------------------------------------
// Tractor

struct TractorWriter {
  const FarmJob& job;
  std::ostringstream s;
  std::vector<std::vector<bool>> written;  // per stage, per task

  std::string title(std::size_t stage, std::size_t task) const {
    return job.stages[stage].name + " " + frame_range_text(job.stages[stage].tasks[task]);
  }

  /// The tasks a task waits on: (stage, task) pairs.
  std::vector<std::pair<std::size_t, std::size_t>> waits_on(std::size_t stage,
                                                            std::size_t task) const {
    std::vector<std::pair<std::size_t, std::size_t>> out;
    const FarmStage& st = job.stages[stage];
    for (const FarmDependency& d : st.depends) {
      const FarmStage& on = job.stages[d.stage];
      if (!d.per_frame) {
        for (std::size_t t = 0; t < on.tasks.size(); ++t) out.emplace_back(d.stage, t);
        continue;
      }
      for (int f : st.tasks[task]) {
        const std::size_t t = task_holding(on, f);
        if (t < on.tasks.size() &&
            std::find(out.begin(), out.end(), std::pair(d.stage, t)) == out.end())
          out.emplace_back(d.stage, t);
      }
    }
    return out;
  }

  /// A Task with the tasks it waits on as its subtasks (written once; an
  /// Instance of it wherever another task waits on it).
  void task(std::size_t stage, std::size_t t, const std::string& indent) {
    if (written[stage][t]) {
      s << indent << "Instance " << tcl_word(title(stage, t)) << "\n";
      return;
    }
    written[stage][t] = true;
    const FarmStage& st = job.stages[stage];
    s << indent << "Task -title " << tcl_word(title(stage, t));
    const auto waits = waits_on(stage, t);
    if (!waits.empty()) {
      s << " -subtasks {\n";
      for (const auto& [ds, dt] : waits) task(ds, dt, indent + "  ");
      s << indent << "}";
    }
    s << " -cmds {\n" << indent << "  RemoteCmd {";
    for (std::size_t i = 0; i < st.command.size(); ++i)
      s << (i ? " " : "") << tcl_word(expand(st.command[i], st.tasks[t]));
    s << "} -service {PixarRender}\n" << indent << "}\n";
  }

  std::string text() {
    written.resize(job.stages.size());
    std::vector<std::vector<bool>> waited(job.stages.size());
    for (std::size_t i = 0; i < job.stages.size(); ++i) {
      written[i].assign(job.stages[i].tasks.size(), false);
      waited[i].assign(job.stages[i].tasks.size(), false);
    }
    for (std::size_t i = 0; i < job.stages.size(); ++i)
      for (std::size_t t = 0; t < job.stages[i].tasks.size(); ++t)
        for (const auto& [ds, dt] : waits_on(i, t)) waited[ds][dt] = true;
    s << "##AlfredToDo 3.0\n"
      << "# Tractor job " << job.name << ", written by ribgen (docs/farm.md): tractor-spool "
      << farm_job_file(job, FarmEngine::kTractor) << "\n"
      << "Job -title " << tcl_word(job.name) << " -subtasks {\n";
    // The tasks nothing waits on, each with what it waits on beneath it.
    for (std::size_t i = 0; i < job.stages.size(); ++i)
      for (std::size_t t = 0; t < job.stages[i].tasks.size(); ++t)
        if (!waited[i][t]) task(i, t, "  ");
    s << "}\n";
    return s.str();
  }
};

}  // namespace

FarmEngine parse_farm_engine(const std::string& text) {
  if (text == "slurm") return FarmEngine::kSlurm;
  if (text == "opencue") return FarmEngine::kOpenCue;
  if (text == "tractor") return FarmEngine::kTractor;
  throw InputError("--farm: unknown engine '" + text + "' (slurm, opencue or tractor)");
}

const char* farm_engine_name(FarmEngine engine) {
  switch (engine) {
    case FarmEngine::kSlurm:
      return "slurm";
    case FarmEngine::kOpenCue:
      return "opencue";
    case FarmEngine::kTractor:
      return "tractor";
  }
  return "";
}

const FarmStage* FarmJob::stage(const std::string& stage_name) const {
  for (const FarmStage& s : stages)
    if (s.name == stage_name) return &s;
  return nullptr;
}

std::vector<std::string> split_command(const std::string& line, const std::string& what) {
  std::vector<std::string> words;
  std::string w;
  bool in_word = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == ' ' || c == '\t' || c == '\n') {
      if (in_word) words.push_back(w);
      w.clear();
      in_word = false;
      continue;
    }
    in_word = true;
    if (c == '\'') {
      const std::size_t end = line.find('\'', i + 1);
      if (end == std::string::npos) throw InputError(what + ": an unterminated ' quote");
      w += line.substr(i + 1, end - i - 1);
      i = end;
    } else if (c == '"') {
      for (++i;; ++i) {
        if (i >= line.size()) throw InputError(what + ": an unterminated \" quote");
        if (line[i] == '"') break;
        if (line[i] == '\\' && i + 1 < line.size() && std::strchr("\"\\$`", line[i + 1])) ++i;
        w += line[i];
      }
    } else if (c == '\\') {
      if (i + 1 >= line.size()) throw InputError(what + ": a \\ at the end");
      w += line[++i];
    } else if (std::strchr("|&;<>()$`", c)) {
      throw InputError(what + ": '" + std::string(1, c) +
                       "' needs a shell; name one explicitly, as in sh -c '...'");
    } else {
      w += c;
    }
  }
  if (in_word) words.push_back(w);
  for (const std::string& word : words)
    if (word.find('\n') != std::string::npos) throw InputError(what + ": a newline inside a word");
  return words;
}

std::string frame_range_text(const std::vector<int>& frames) {
  std::string out;
  for (std::size_t i = 0; i < frames.size();) {
    // The longest run of one step from frames[i] (a step of 1 from two
    // frames, of more from three).
    std::size_t j = i + 1;
    const int step = j < frames.size() ? frames[j] - frames[i] : 1;
    while (j < frames.size() && frames[j] - frames[j - 1] == step) ++j;
    if (step > 1 && j - i < 3) j = i + 1;
    if (!out.empty()) out += ",";
    out += std::to_string(frames[i]);
    if (j - i > 1)
      out += "-" + std::to_string(frames[j - 1]) + (step > 1 ? "x" + std::to_string(step) : "");
    i = j;
  }
  return out;
}

std::size_t task_holding(const FarmStage& stage, int frame) {
  for (std::size_t t = 0; t < stage.tasks.size(); ++t)
    if (std::binary_search(stage.tasks[t].begin(), stage.tasks[t].end(), frame)) return t;
  return stage.tasks.size();
}

std::string expand(const FarmArg& arg, const std::vector<int>& frames) {
  std::string out;
  for (const FarmPart& p : arg) {
    if (p.token == FarmToken::kText)
      out += p.text;
    else if (p.token == FarmToken::kFrames)
      out += frame_range_text(frames);
    else
      out += frame_digits(frames.front());
  }
  return out;
}

FarmJob build_farm_job(const Groom& groom, const FarmRequest& r) {
  if (r.frames.empty()) throw InputError("farm job: no frames");
  if (r.chunk < 1) throw InputError("--chunk: a chunk holds at least 1 frame");
  if (r.job_name.empty() || !std::all_of(r.job_name.begin(), r.job_name.end(), name_char) ||
      r.job_name[0] == '-' || r.job_name[0] == '.')
    throw InputError("--job-name: '" + r.job_name +
                     "': letters, digits, '_', '-' and '.', not starting with '-' or '.'");
  require_absolute(r.ribgen, "ribgen");
  require_absolute(r.groom_file, "the groom");
  require_absolute(r.options.out_dir, "the output folder");
  require_absolute(r.working_folder, "the working folder");
  if (r.preview) require_absolute(r.preview_program, "feather-preview");
  if (r.options.archives_only && (r.preview || !r.render_command.empty()))
    throw InputError(std::string(r.preview ? "--preview" : "--render-cmd") +
                     ": not with --archives-only, which writes no frame to render");

  FarmJob job;
  job.name = r.job_name;
  job.out_dir = r.options.out_dir;
  job.working_folder = r.working_folder;
  job.frames = r.frames;
  job.chunk = r.chunk;
  job.show = r.show;
  job.shot = r.shot;
  job.user = r.user;
  job.facility = r.facility;
  const std::vector<FarmArg> ribgen_head = {text(r.ribgen), text(r.groom_file), text("--frames")};
  const std::string stem = job.out_dir + "/" + groom.name + ".";

  const bool simulated = simulates(groom);
  if (simulated && r.simulate) {
    FarmStage sim;
    sim.name = "simulate";
    sim.command = ribgen_head;
    for (FarmArg a : {around("", FarmToken::kFrames, ""), text("--out"), text(job.out_dir),
                      text("--simulate-only"), text("-q")})
      sim.command.push_back(std::move(a));
    sim.tasks = {r.frames};
    job.stages.push_back(std::move(sim));
  }
  FarmStage gen;
  gen.name = "generate";
  gen.command = ribgen_head;
  gen.command.push_back(around("", FarmToken::kFrames, ""));
  gen.command.push_back(text("--out"));
  gen.command.push_back(text(job.out_dir));
  if (simulated) gen.command.push_back(text("--reuse-dynamics"));
  // The simulation task writes the pattern files; the chunks read them.
  if (!job.stages.empty() || r.options.reuse_patterns)
    gen.command.push_back(text("--reuse-patterns"));
  gen.command.push_back(text("-q"));
  add_option_flags(gen.command, r.options, r.threads);
  gen.tasks = chunks_of(r.frames, r.chunk);
  if (!job.stages.empty()) gen.depends.push_back({0, false});
  job.stages.push_back(std::move(gen));
  const std::size_t generate = job.stages.size() - 1;

  if (!r.render_command.empty()) {
    const std::vector<std::string> words = split_command(r.render_command, "--render-cmd");
    if (words.empty()) throw InputError("--render-cmd: an empty command");
    // A program named by a path is taken as the nodes have it; a bare name
    // is looked up here.
    std::vector<std::string> program = words;
    if (words[0].find('/') == std::string::npos) program[0] = find_program(words[0]);
    if (program[0].empty())
      throw InputError(
          "--render-cmd: '" + words[0] +
          "' is not a program on PATH here; name it by its absolute path on the nodes");
    if (program[0][0] != '/')
      throw InputError("--render-cmd: '" + words[0] + "': the program's path must be absolute");
    FarmStage render;
    render.name = "render";
    render.render = true;
    render.command = render_command(program, stem, ".rib");
    render.tasks = one_each(r.frames);
    // Shadow passes render before their frame, after the chunk that wrote them.
    for (const ShadowMap& m : shadow_maps(groom, r.options, r.frames.front())) {
      const std::string light = groom.lights[m.light].name;
      FarmStage pass;
      pass.name = "shadow_" + light;
      pass.render = true;
      pass.command = render_command(program, stem, ".shadow_" + light + ".rib");
      pass.tasks = one_each(r.frames);
      pass.depends.push_back({generate, true});
      render.depends.push_back({job.stages.size(), true});
      job.stages.push_back(std::move(pass));
    }
    if (render.depends.empty()) render.depends.push_back({generate, true});
    job.stages.push_back(std::move(render));
  }
  if (r.preview) {
    FarmStage preview;
    preview.name = "preview";
    preview.render = true;
    preview.command = {text(r.preview_program),
                       around(stem, FarmToken::kFrame, ".rib"),
                       text("-o"),
                       around(stem, FarmToken::kFrame, ".preview.exr"),
                       text("--png"),
                       around(stem, FarmToken::kFrame, ".preview.png"),
                       text("-q")};
    preview.tasks = one_each(r.frames);
    preview.depends.push_back({generate, true});
    job.stages.push_back(std::move(preview));
  }
  return job;
}

std::string farm_job_text(const FarmJob& job, FarmEngine engine) {
  switch (engine) {
    case FarmEngine::kSlurm:
      return slurm_text(job);
    case FarmEngine::kOpenCue:
      return opencue_text(job);
    case FarmEngine::kTractor:
      return TractorWriter{job, {}, {}}.text();
  }
  return {};
}

std::string farm_job_file(const FarmJob& job, FarmEngine engine) {
  const char* suffix = engine == FarmEngine::kSlurm     ? ".slurm.sh"
                       : engine == FarmEngine::kOpenCue ? ".cue.xml"
                                                        : ".alf";
  return job.out_dir + "/" + job.name + suffix;
}

std::string write_farm_job(const FarmJob& job, FarmEngine engine) {
  const std::string path = farm_job_file(job, engine);
  std::string error;
  if (!write_file_atomically(path, farm_job_text(job, engine), error)) throw InputError(error);
  return path;
}

std::string find_program(const std::string& name) {
  if (name.empty()) return {};
  if (name.find('/') != std::string::npos) return ::access(name.c_str(), X_OK) == 0 ? name : "";
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    if (dir.empty()) continue;
    const std::string p = dir + "/" + name;
    if (::access(p.c_str(), X_OK) == 0) return p;
  }
  return {};
}

namespace {

/// The client's command line for a job file, without checking it exists.
std::vector<std::string> client_command(FarmEngine engine, const std::string& job_file) {
  switch (engine) {
    case FarmEngine::kSlurm:
      return {find_program("sh"), job_file};
    case FarmEngine::kOpenCue:
      return {find_program("python3"), "-c",
              "import sys, opencue\n"
              "for name in opencue.api.launchSpec(open(sys.argv[1]).read()): print(name)",
              job_file};
    case FarmEngine::kTractor:
      return {find_program("tractor-spool"), job_file};
  }
  return {};
}

/// Runs a command; its exit status, or -1 when it could not start.
int run(const std::vector<std::string>& command) {
  std::vector<char*> argv;
  for (const std::string& a : command) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (::posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  if (::waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

std::string farm_client(FarmEngine engine) {
  switch (engine) {
    case FarmEngine::kSlurm:
      return find_program("sbatch");
    case FarmEngine::kTractor:
      return find_program("tractor-spool");
    case FarmEngine::kOpenCue: {
      const std::string python = find_program("python3");
      if (python.empty() || run({python, "-c", "import opencue"}) != 0) return {};
      return python;
    }
  }
  return {};
}

void submit_farm_job(const std::string& job_file, FarmEngine engine) {
  static const char* const clients[] = {"sbatch (Slurm's client)",
                                        "python3 with OpenCue's opencue module",
                                        "tractor-spool (Tractor's client)"};
  const char* client = clients[int(engine)];
  if (farm_client(engine).empty())
    throw InputError(std::string("--submit: ") + client + " is not installed here; submit " +
                     job_file + " from a machine that has it");
  std::fflush(stdout);
  const int status = run(client_command(engine, job_file));
  if (status != 0)
    throw InputError(std::string("--submit: ") + client + " failed (exit status " +
                     std::to_string(status) + ") submitting " + job_file);
}

FEATHERS_NAMESPACE_END
}  // namespace feathers
