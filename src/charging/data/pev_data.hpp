#pragma once
// Loads config/data into FleetData. This is the PEV model's only file reading besides the
// scenario file; every error is a ConfigError naming the file, the line and what was expected
// (the tools exit 2). JSON files are read through yaml-cpp, which parses JSON and, unlike
// nlohmann-json 3.11, keeps the line of every value for the error messages.
#include <map>
#include <string>

#include "charging/model/fleet_data.hpp"

namespace pevsched {

// File names inside `dir` (config key data.*); the defaults are what config/data ships.
struct DataFiles {
  std::string dir = "data";
  std::string day_ahead = "nl_day_ahead_prices_2023.csv";
  std::string house_loads = "residential_loads_15min_2019.csv";
  int house_loads_year = 2019;  // the year the loads' `slot` column counts from
  std::string ev_specs = "elaad_ev_specs.json";
  std::string arrival_weekday = "elaad_distribution-of-arrival.csv";
  std::string arrival_weekend = "elaad_distribution-of-arrival-weekend.csv";
  std::string energy_demand = "elaad_distribution-of-energy-demand.csv";
  std::string connection_time = "elaad_distribution-of-connection-time.csv";
  std::string time_of_stay = "elaad_time_of_stay_given_arrival_hour.csv";
  // TOU tariff name -> JSON file. "nl_day_ahead" is the day-ahead CSV and is always present.
  std::map<std::string, std::string> tariffs = {
      {"sce_tou_ev_4", "tariff_sce_tou_ev_4_march_2019.json"},
      {"sce_tou_ev_8", "tariff_sce_tou_ev_8_june_2019.json"},
      {"pge_a10", "tariff_pge_a10_tou_aug_2019.json"},
  };

  std::string Path(const std::string& file) const;
};

FleetData LoadFleetData(const DataFiles& files);

// The single loaders, for tests and tools.
DayAheadPrices LoadDayAheadPrices(const std::string& path);
HouseLoads LoadHouseLoads(const std::string& path, int year);
TouTariff LoadTouTariff(const std::string& path, const std::string& name);
std::vector<EvModel> LoadEvModels(const std::string& path);
KindCurves LoadArrivalCurves(const std::string& path);
KindCurves LoadExceedanceCurves(const std::string& path);
std::vector<std::vector<double>> LoadStayGivenArrivalHour(const std::string& path);

}  // namespace pevsched
