// SPDX-License-Identifier: GPL-3.0-or-later
// One libsimavr ATmega2560 per module, their UARTs wired as the robot's connections.
//
// simavr 1.6 traps handled here (docs/hardware.md "A module of its own"):
//  - its UART paces bytes at 11 bits (and would print them on stdout): cycles_per_byte is set to
//    the firmware's 10 bits at 250 000 baud, and the stdio and poll-sleep flags are cleared;
//  - a sleeping core jumps to its next timer: a timer every kSliceCycles bounds the jump, so no
//    MCU runs further ahead of the others than one slice.
#include "hormodular/board/emulated_modules.hpp"

#include <simavr/avr_eeprom.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_cycle_timers.h>
#include <simavr/sim_irq.h>

#include <cmath>
#include <cstring>
#include <string>

#include "board/simavr_support.hpp"
#include "module.h"
#include "protocol.h"

namespace hormodular {

// The firmware's clock (module.h) and what the host says of it agree.
static_assert(EmulatedModules::kCommunicationPeriod * 1000 == HM_SERVO_FRAME_MS * HM_FRAMES_PER_COMMUNICATION,
              "t_comm: firmware/module/module.h and EmulatedModules::kCommunicationPeriod disagree");

static_assert(EmulatedModuleStatus::kOriginNone == HM_ORIGIN_NONE &&
                  EmulatedModuleStatus::kOriginTable == HM_ORIGIN_TABLE &&
                  EmulatedModuleStatus::kOriginDefault == HM_ORIGIN_DEFAULT &&
                  EmulatedModuleStatus::kOriginRule == HM_ORIGIN_RULE,
              "the gait origins: firmware/module/module.h and EmulatedModuleStatus disagree");

namespace {

constexpr avr_cycle_count_t kSliceCycles = 800;    // 50 us: how far apart the MCUs' clocks may be
constexpr avr_cycle_count_t kCyclesPerByte = 640;  // 10 bits at 250 000 baud, 16 MHz
constexpr double kHangSeconds = 1.0;               // no communication step this long: the firmware hangs
// ATmega2560 data addresses.
constexpr avr_io_addr_t kDdrb = 0x24, kGpior1 = 0x4A, kGpior2 = 0x4B, kTccr1a = 0x80, kOcr1al = 0x88, kOcr1ah = 0x89;
constexpr std::uint8_t kCom1a1 = 0x80, kPb5 = 0x20;

avr_cycle_count_t boundSleep(avr_t*, avr_cycle_count_t when, void*) {
  return when + kSliceCycles;
}

struct Endpoint {
  int module = -1, connector = -1;
  std::size_t link = 0;
};

}  // namespace

struct EmulatedModules::Impl {
  struct Mcu;
  struct UartHook {
    Impl* impl;
    int module, connector;
  };
  struct Mcu {
    avr_t* avr = nullptr;
    bool initialized = false;
    double frequency = kClockHz;
    avr_cycle_count_t start = 0;  // avr->cycle at time 0
    double origin = 0;            // the target cycle count at time t is origin + t · frequency
    std::array<avr_uart_t*, 4> uarts{};
    std::array<avr_irq_t*, 4> input{};
    std::array<Endpoint, 4> peer{};  // who each connector is wired to
    std::array<UartHook, 4> hooks{};
    long lastStep = -1;
    double lastStepAt = 0;
    bool halted = false;
  };

  std::vector<Mcu> mcus;
  std::vector<EmulatedModulesSetup::Link> links;
  std::vector<bool> connected;

  void wire(std::size_t index) {
    const auto& link = links[index];
    mcus[static_cast<size_t>(link.a)].peer[static_cast<size_t>(link.ca)] = {link.b, link.cb, index};
    mcus[static_cast<size_t>(link.b)].peer[static_cast<size_t>(link.cb)] = {link.a, link.ca, index};
  }
  double now = 0;
  std::uint64_t bytes = 0;

  ~Impl() {
    for (Mcu& m : mcus) {
      if (!m.avr) continue;
      if (m.initialized) {
        avr_terminate(m.avr);
        freeIrqs(m.avr);
      }
      std::free(m.avr);
    }
  }

  static void onUartOutput(avr_irq_t*, uint32_t value, void* param) {
    auto* hook = static_cast<UartHook*>(param);
    Impl& impl = *hook->impl;
    const Endpoint& peer = impl.mcus[static_cast<size_t>(hook->module)].peer[static_cast<size_t>(hook->connector)];
    if (peer.module < 0 || !impl.connected[peer.link]) return;  // nothing bolted there, or the wires are cut
    ++impl.bytes;
    avr_raise_irq(impl.mcus[static_cast<size_t>(peer.module)].input[static_cast<size_t>(peer.connector)], value & 0xff);
  }

  const std::uint8_t* statusBlock(const Mcu& m) const {
    const unsigned address = m.avr->data[kGpior1] | (m.avr->data[kGpior2] << 8);
    if (address < 0x200 || address + sizeof(hm_status) > m.avr->ramend + 1u) return nullptr;
    const std::uint8_t* block = m.avr->data + address;
    std::uint16_t magic;
    std::memcpy(&magic, block, sizeof magic);
    return magic == HM_STATUS_MAGIC ? block : nullptr;
  }

  hm_status read(int module) const {
    hm_status s{};
    if (const std::uint8_t* block = statusBlock(mcus.at(static_cast<size_t>(module))))
      std::memcpy(&s, block, sizeof s);
    else
      s.step = -1;
    return s;
  }
};

EmulatedModules::EmulatedModules(const EmulatedModulesSetup& setup) : impl_(std::make_unique<Impl>()) {
  emulation::installLogger();
  const std::string elf = setup.firmware.string();
  const std::size_t count = setup.orientations.size();
  if (count == 0) throw Error("emulated modules: a robot of no modules");
  if (setup.driftPpm.size() != count) throw Error("emulated modules: one drift per module");
  impl_->mcus.resize(count);
  impl_->connected.assign(setup.links.size(), true);
  for (std::size_t l = 0; l < setup.links.size(); ++l) {
    const auto& link = setup.links[l];
    for (auto [module, connector] : {std::pair{link.a, link.ca}, std::pair{link.b, link.cb}}) {
      if (module < 0 || static_cast<std::size_t>(module) >= count || connector < 0 || connector > 3)
        throw Error("emulated modules: link " + std::to_string(l) + " names module " + std::to_string(module) +
                    " connector " + std::to_string(connector));
      if (impl_->mcus[static_cast<size_t>(module)].peer[static_cast<size_t>(connector)].module >= 0)
        throw Error("emulated modules: module " + std::to_string(module) + "'s connector " + std::to_string(connector) +
                    " is wired twice");
    }
    impl_->links.push_back(link);
    impl_->wire(l);
  }
  for (std::size_t i = 0; i < count; ++i) {
    Impl::Mcu& m = impl_->mcus[i];
    elf_firmware_t fw;
    std::memset(&fw, 0, sizeof fw);
    if (elf_read_firmware(elf.c_str(), &fw) != 0 || fw.flashsize == 0) {
      emulation::freeFirmware(fw);
      throw Error({setup.firmware, 0},
                  "not a readable AVR ELF file with a program (build one with hormodular "
                  "module-firmware --gaits DIR -o FILE.hex --elf FILE.elf)");
    }
    if (fw.mmcu[0] && std::strcmp(fw.mmcu, "atmega2560") != 0) {
      const std::string mmcu = fw.mmcu;
      emulation::freeFirmware(fw);
      throw Error({setup.firmware, 0}, "built for the " + mmcu + "; the modules are ATmega2560");
    }
    m.avr = avr_make_mcu_by_name("atmega2560");
    if (!m.avr) {
      emulation::freeFirmware(fw);
      throw Error("emulated modules: this libsimavr has no ATmega2560 core");
    }
    m.avr->log = LOG_ERROR;
    if (avr_init(m.avr) != 0) {
      emulation::freeFirmware(fw);
      throw Error("emulated modules: avr_init failed");
    }
    m.initialized = true;
    m.frequency = kClockHz * (1.0 + setup.driftPpm[i] * 1e-6);
    m.avr->frequency = static_cast<uint32_t>(kClockHz);
    fw.frequency = static_cast<uint32_t>(kClockHz);
    avr_load_firmware(m.avr, &fw);
    emulation::freeFirmware(fw);
    m.avr->sleep = emulation::noSleep;
    std::array<std::uint8_t, 4> eeprom{setup.orientations[i][0], setup.orientations[i][1], setup.orientations[i][2],
                                       static_cast<std::uint8_t>(setup.defaultGait ? 0 : 1)};
    avr_eeprom_desc_t desc{eeprom.data(), 0, static_cast<uint32_t>(eeprom.size())};
    avr_ioctl(m.avr, AVR_IOCTL_EEPROM_SET, &desc);  // 1.6 answers non-zero even when it wrote
    for (avr_io_t* io = m.avr->io_port; io; io = io->next)
      if (io->kind && std::strcmp(io->kind, "uart") == 0) {
        auto* uart = reinterpret_cast<avr_uart_t*>(io);
        if (uart->name >= '0' && uart->name <= '3') m.uarts[static_cast<size_t>(uart->name - '0')] = uart;
      }
    for (int c = 0; c < 4; ++c) {
      if (!m.uarts[static_cast<size_t>(c)])
        throw Error("emulated modules: libsimavr's ATmega2560 lacks UART " + std::to_string(c));
      const char name = static_cast<char>('0' + c);
      uint32_t flags = 0;
      avr_ioctl(m.avr, AVR_IOCTL_UART_GET_FLAGS(name), &flags);
      flags &= ~static_cast<uint32_t>(AVR_UART_FLAG_POLL_SLEEP | AVR_UART_FLAG_STDIO);
      avr_ioctl(m.avr, AVR_IOCTL_UART_SET_FLAGS(name), &flags);
      m.hooks[static_cast<size_t>(c)] = {impl_.get(), static_cast<int>(i), c};
      avr_irq_register_notify(avr_io_getirq(m.avr, AVR_IOCTL_UART_GETIRQ(name), UART_IRQ_OUTPUT), Impl::onUartOutput,
                              &m.hooks[static_cast<size_t>(c)]);
      m.input[static_cast<size_t>(c)] = avr_io_getirq(m.avr, AVR_IOCTL_UART_GETIRQ(name), UART_IRQ_INPUT);
    }
    avr_cycle_timer_register(m.avr, kSliceCycles, boundSleep, nullptr);
    m.start = m.avr->cycle;
    m.origin = static_cast<double>(m.start);
  }
}

EmulatedModules::~EmulatedModules() = default;

int EmulatedModules::modules() const {
  return static_cast<int>(impl_->mcus.size());
}

double EmulatedModules::time() const {
  return impl_->now;
}

void EmulatedModules::advanceTo(double seconds) {
  if (!(seconds >= impl_->now)) return;
  const double sliceSeconds = static_cast<double>(kSliceCycles) / kClockHz;
  while (impl_->now < seconds) {
    const double next = std::min(seconds, impl_->now + sliceSeconds);
    for (std::size_t i = 0; i < impl_->mcus.size(); ++i) {
      Impl::Mcu& m = impl_->mcus[i];
      if (m.halted) continue;
      const auto target = static_cast<avr_cycle_count_t>(std::llround(m.origin + next * m.frequency));
      while (m.avr->cycle < target) {
        const int state = avr_run(m.avr);
        if (state == cpu_Done || state == cpu_Crashed)
          throw Error("emulated module " + std::to_string(i) + ": its firmware " +
                      (state == cpu_Crashed ? "crashed" : "stopped") + " at " + std::to_string(next) + " s");
      }
      for (avr_uart_t* uart : m.uarts) uart->cycles_per_byte = kCyclesPerByte;
    }
    impl_->now = next;
  }
  for (std::size_t i = 0; i < impl_->mcus.size(); ++i) {
    Impl::Mcu& m = impl_->mcus[i];
    if (m.halted) continue;
    const long step = impl_->read(static_cast<int>(i)).step;
    if (step != m.lastStep) {
      m.lastStep = step;
      m.lastStepAt = impl_->now;
    } else if (impl_->now - m.lastStepAt > kHangSeconds) {
      throw Error("emulated module " + std::to_string(i) + ": its firmware made no communication step from " +
                  std::to_string(m.lastStepAt) + " s to " + std::to_string(impl_->now) +
                  " s (it hangs, or is not the module firmware)");
    }
  }
}

std::optional<double> EmulatedModules::jointTargetDeg(int module) const {
  const avr_t* avr = impl_->mcus.at(static_cast<size_t>(module)).avr;
  if (!(avr->data[kTccr1a] & kCom1a1) || !(avr->data[kDdrb] & kPb5)) return std::nullopt;  // no pulse on OC1A
  const double pulseUs = (avr->data[kOcr1al] | (avr->data[kOcr1ah] << 8)) / 2.0;
  if (pulseUs < HM_PULSE_MIN_US * 0.9 || pulseUs > HM_PULSE_MAX_US * 1.1) return std::nullopt;  // no servo pulse
  // The firmware's mapping (avr_main.c's servo_set) read back: the servo's angle, less its centre.
  return (pulseUs - HM_PULSE_MIN_US) * static_cast<double>(HM_ANGLE_MAX) / (HM_PULSE_MAX_US - HM_PULSE_MIN_US) -
         HM_ANGLE_START;
}

EmulatedModuleStatus EmulatedModules::status(int module) const {
  const hm_status s = impl_->read(module);
  EmulatedModuleStatus out;
  if (s.flags & HM_STATUS_LOCAL_ID) out.localId = s.local_id;
  out.root = (s.flags & HM_STATUS_ROOT) != 0;
  if (s.flags & HM_STATUS_SIGNATURE) out.signature = s.signature;
  if (s.flags & HM_STATUS_KEY) out.key = s.key;
  if (s.discovered_step >= 0) out.discoveredStep = s.discovered_step;
  out.step = s.step;
  out.origin = s.origin;
  out.usedConnectors = s.used_count;
  out.running = (s.flags & HM_STATUS_RUNNING) != 0;
  out.amplitude = s.amplitude;
  out.offset = s.offset;
  out.phaseDeg = s.phase_deg;
  out.frequencyHz = s.frequency_hz;
  out.framesDropped = s.frames_dropped;
  out.framesOverflow = s.frames_overflow;
  out.framesIgnored = s.frames_ignored;
  out.busiestCommunicationCycles = s.busiest_communication_cycles;
  out.busiestControlCycles = s.busiest_control_cycles;
  out.busiestRuleCycles = s.busiest_rule_cycles;
  out.ruleEvaluations = s.rule_evaluations;
  return out;
}

void EmulatedModules::setLinkConnected(std::size_t index, bool connected) {
  impl_->connected.at(index) = connected;
  if (connected) impl_->wire(index);  // its connectors may have been wired to another since
}

std::size_t EmulatedModules::addLink(const EmulatedModulesSetup::Link& link) {
  for (auto [module, connector] : {std::pair{link.a, link.ca}, std::pair{link.b, link.cb}})
    if (module < 0 || static_cast<std::size_t>(module) >= impl_->mcus.size() || connector < 0 || connector > 3 ||
        (impl_->mcus[static_cast<size_t>(module)].peer[static_cast<size_t>(connector)].module >= 0 &&
         impl_->connected[impl_->mcus[static_cast<size_t>(module)].peer[static_cast<size_t>(connector)].link]))
      throw Error("emulated modules: module " + std::to_string(module) + "'s connector " + std::to_string(connector) +
                  " is not free to wire");
  const std::size_t index = impl_->connected.size();
  impl_->connected.push_back(true);
  impl_->links.push_back(link);
  impl_->wire(index);
  return index;
}

void EmulatedModules::halt(int module) {
  impl_->mcus.at(static_cast<size_t>(module)).halted = true;
}

void EmulatedModules::setDriftPpm(int module, double ppm) {
  Impl::Mcu& m = impl_->mcus.at(static_cast<size_t>(module));
  const double frequency = kClockHz * (1.0 + ppm * 1e-6);
  m.origin += impl_->now * (m.frequency - frequency);  // the count at this time stays; the new rate from now on
  m.frequency = frequency;
}

void EmulatedModules::setOrientation(int module, const std::array<std::uint8_t, 3>& quarterTurns) {
  Impl::Mcu& m = impl_->mcus.at(static_cast<size_t>(module));
  std::array<std::uint8_t, 3> bytes = quarterTurns;
  avr_eeprom_desc_t desc{bytes.data(), 0, static_cast<uint32_t>(bytes.size())};
  avr_ioctl(m.avr, AVR_IOCTL_EEPROM_SET, &desc);
}

void EmulatedModules::inject(int module, int connector, const std::vector<std::uint8_t>& bytes) {
  avr_irq_t* input = impl_->mcus.at(static_cast<size_t>(module)).input.at(static_cast<size_t>(connector));
  for (std::uint8_t byte : bytes) avr_raise_irq(input, byte);
}

std::uint64_t EmulatedModules::cycles(int module) const {
  const Impl::Mcu& m = impl_->mcus.at(static_cast<size_t>(module));
  return m.avr->cycle - m.start;
}

std::uint64_t EmulatedModules::bytesSent() const {
  return impl_->bytes;
}

}  // namespace hormodular
