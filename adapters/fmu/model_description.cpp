// modelDescription.xml for FMI 2.0 and 3.0, from the FMU's variable list (fmu.hpp), which comes
// from the key table.
#include <fmt/format.h>
#include <set>

#include "fmu.hpp"

namespace dexelmill::fmu {

namespace {

std::string xml(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string number(double v) { return fmt::format("{:.17g}", v); }

const char* causality(const Variable& v) {
  switch (v.causality) {
    case Causality::parameter: return "parameter";
    case Causality::input: return "input";
    case Causality::output: return "output";
    case Causality::independent: return "independent";
  }
  return "";
}

// Inputs continuous (they change every step), outputs discrete (they change at communication
// points only), parameters fixed, the independent variable (time) continuous.
const char* variability(const Variable& v) {
  if (v.causality == Causality::parameter) return "fixed";
  if (v.causality == Causality::input || v.causality == Causality::independent) return "continuous";
  return v.type == Type::real ? "continuous" : "discrete";
}

const char* kDescription =
    "dexelmill: milling forces and regenerative chatter in the time domain (dexel workpiece, SI units); one "
    "communication step runs whole cycles of simulation.dt * simulation.substeps, the inputs ramped over them";

}  // namespace

std::string model_description(int version) {
  const auto& vars = variables();
  std::set<std::string> units;
  for (const Variable& v : vars) {
    if (v.type == Type::real && !v.unit.empty()) units.insert(v.unit);
  }
  std::string s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  const std::string head_attrs = fmt::format(
      "modelName=\"dexelmill\" description=\"{}\" generationTool=\"dexelmill 0.1.0\" variableNamingConvention=\"structured\"",
      xml(kDescription));
  if (version == 2) {
    s += fmt::format("<fmiModelDescription fmiVersion=\"2.0\" {} guid=\"{}\" numberOfEventIndicators=\"0\">\n", head_attrs,
                     token());
    s += "  <CoSimulation modelIdentifier=\"dexelmill\" canHandleVariableCommunicationStepSize=\"true\" "
         "canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" canNotUseMemoryManagementFunctions=\"true\" "
         "canInterpolateInputs=\"true\" maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\"/>\n";
  } else {
    s += fmt::format("<fmiModelDescription fmiVersion=\"3.0\" {} instantiationToken=\"{}\">\n", head_attrs, token());
    s += "  <CoSimulation modelIdentifier=\"dexelmill\" canHandleVariableCommunicationStepSize=\"true\" "
         "canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\" canReturnEarlyAfterIntermediateUpdate=\"false\" "
         "providesIntermediateUpdate=\"false\" hasEventMode=\"false\"/>\n";
  }
  s += "  <UnitDefinitions>\n";
  for (const auto& u : units) s += fmt::format("    <Unit name=\"{}\"/>\n", xml(u));
  s += "  </UnitDefinitions>\n";
  s += "  <LogCategories>\n"
       "    <Category name=\"logStatusError\" description=\"refused calls and inputs, with the key and the allowed range\"/>\n"
       "    <Category name=\"logStatusWarning\" description=\"refused inputs and halted cuts during a step\"/>\n"
       "    <Category name=\"logEvents\" description=\"other messages\"/>\n"
       "  </LogCategories>\n";
  s += "  <DefaultExperiment startTime=\"0\" stopTime=\"0.5\" stepSize=\"0.001\"/>\n";
  s += "  <ModelVariables>\n";
  for (const Variable& v : vars) {
    const std::string common = fmt::format("name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
                                           xml(v.name), v.vr, xml(v.description), causality(v), variability(v));
    // Outputs are calculated; the independent variable's start is the start time of initialization.
    const bool has_start = v.causality != Causality::output && v.causality != Causality::independent;
    const std::string init = v.causality == Causality::parameter ? " initial=\"exact\"" : "";
    const std::string unit = v.type == Type::real && !v.unit.empty() ? fmt::format(" unit=\"{}\"", xml(v.unit)) : "";
    std::string start;
    if (has_start) {
      switch (v.type) {
        case Type::real: start = fmt::format(" start=\"{}\"", number(v.start)); break;
        case Type::integer: start = fmt::format(" start=\"{}\"", static_cast<long long>(v.start)); break;
        case Type::boolean: start = fmt::format(" start=\"{}\"", v.start != 0.0 ? "true" : "false"); break;
        case Type::string: start = fmt::format(" start=\"{}\"", xml(v.start_text)); break;
      }
    }
    if (version == 2) {
      const char* type = v.type == Type::real ? "Real" : v.type == Type::integer ? "Integer" : v.type == Type::boolean ? "Boolean" : "String";
      s += fmt::format("    <ScalarVariable {}{}>\n      <{}{}{}/>\n    </ScalarVariable>\n", common, init, type, start, unit);
    } else {
      const char* type = v.type == Type::real ? "Float64" : v.type == Type::integer ? "Int32" : v.type == Type::boolean ? "Boolean" : "String";
      if (v.type == Type::string) {  // FMI 3: a string's start value is a child element
        s += fmt::format("    <String {}{}>\n      <Start value=\"{}\"/>\n    </String>\n", common, init, xml(v.start_text));
      } else {
        s += fmt::format("    <{} {}{}{}{}/>\n", type, common, init, start, unit);
      }
    }
  }
  s += "  </ModelVariables>\n  <ModelStructure>\n";
  if (version == 2) {
    s += "    <Outputs>\n";
    for (const Variable& v : vars) {
      if (v.causality == Causality::output) s += fmt::format("      <Unknown index=\"{}\"/>\n", v.vr + 1);
    }
    s += "    </Outputs>\n    <InitialUnknowns>\n";
    for (const Variable& v : vars) {
      if (v.causality == Causality::output) s += fmt::format("      <Unknown index=\"{}\"/>\n", v.vr + 1);
    }
    s += "    </InitialUnknowns>\n";
  } else {
    for (const Variable& v : vars) {
      if (v.causality == Causality::output) s += fmt::format("    <Output valueReference=\"{}\"/>\n", v.vr);
    }
    for (const Variable& v : vars) {
      if (v.causality == Causality::output) s += fmt::format("    <InitialUnknown valueReference=\"{}\"/>\n", v.vr);
    }
  }
  s += "  </ModelStructure>\n</fmiModelDescription>\n";
  return s;
}

}  // namespace dexelmill::fmu
