// RenderOptionList (option_list.h): the render subcommand's options filled without an argv.
#include "option_list.h"

#include <set>

#include "command_line.h"

namespace pcube::cli {

RenderOptionList::RenderOptionList() : cl_(MakeCommandLine()) {
  for (CLI::Option* o : cl_->render->get_options())
    for (const std::string& name : o->get_lnames()) options_["--" + name] = o;
}

RenderOptionList::~RenderOptionList() = default;

bool RenderOptionList::Has(const std::string& option, bool* flag) const {
  auto it = options_.find(option);
  if (it == options_.end()) return false;
  if (flag != nullptr) *flag = it->second->get_expected_min() == 0;
  return true;
}

Status RenderOptionList::Parse(const OptionPairs& options, RenderSetup* setup) {
  CommandLine& cl = *cl_;
  cl.render_flags = RenderFlags();  // CLI11 holds the fields' addresses, which stay
  cl.render_in = InputOptions();
  cl.render->clear();
  std::vector<CLI::Option*> given;
  std::set<std::string> names;
  for (const auto& [option, text] : options) {
    auto it = options_.find(option);
    if (it == options_.end()) return Status::Error(option + ": not an option of pcube render");
    CLI::Option* o = it->second;
    if (o->count() == 0) given.push_back(o);
    names.insert(option);
    o->add_result(o->get_expected_min() == 0 ? o->get_flag_value(option, "") : text);
  }
  try {
    for (CLI::Option* o : given) o->run_callback();
  } catch (const CLI::Error& e) {
    return Status::Error(e.what());
  }
  return ParseRenderOptions(cl.render_in, cl.render_flags, OptionsGiven(std::move(names)), setup);
}

}  // namespace pcube::cli
