// Runs MRPT's CRangeBearingKFSLAM2D on the estimator inputs `ekf-slam run --inputs`
// wrote (format in src/runner/inputs.rs), timing only the filter calls, and writes the
// final pose and map in the format of `ekf-slam run --estimate`.
//
//   mrpt_kfslam INPUTS {naive|davison} ESTIMATE_OUT
//
// Prints one JSON object on stdout: method, steps, filter_time_s, filter_us_per_step.

#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CObservationBearingRange.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/poses/CPosePDFGaussian.h>
#include <mrpt/slam/CRangeBearingKFSLAM2D.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace
{
struct Obs
{
	long id;
	double range, bearing;
};

struct Step
{
	double dt, v, omega, ds, dtheta;
	std::vector<Obs> obs;
};

struct Inputs
{
	double sigma_v = 0, sigma_omega = 0, sigma_range = 0, sigma_bearing = 0;
	double min_range = 0, max_range = 0, fov = 0;
	double x0 = 0, y0 = 0, th0 = 0;
	std::vector<Step> steps;
};

Inputs read_inputs(const std::string& path)
{
	std::ifstream in(path);
	if (!in) throw std::runtime_error("cannot open " + path);
	Inputs r;
	std::string line;
	bool magic = false;
	while (std::getline(in, line))
	{
		if (line.empty() || line[0] == '#') continue;
		std::istringstream f(line);
		std::string tag;
		f >> tag;
		if (!magic)
		{
			// The first record names the format; anything else is not our file.
			if (line != "ekf-slam-inputs 1")
				throw std::runtime_error(path + ": not an ekf-slam-inputs 1 file");
			magic = true;
			continue;
		}
		if (tag == "odometry_std") f >> r.sigma_v >> r.sigma_omega;
		else if (tag == "sensor_std")
			f >> r.sigma_range >> r.sigma_bearing;
		else if (tag == "sensor_range")
			f >> r.min_range >> r.max_range >> r.fov;
		else if (tag == "initial")
			f >> r.x0 >> r.y0 >> r.th0;
		else if (tag == "landmark")
			continue;  // truth: for the comparison script, not the filter
		else if (tag == "step")
		{
			Step s{};
			long k;
			double time, tx, ty, tth;
			f >> k >> time >> s.dt >> s.v >> s.omega >> s.ds >> s.dtheta >> tx >>
				ty >> tth;
			r.steps.push_back(s);
		}
		else if (tag == "obs")
		{
			if (r.steps.empty())
				throw std::runtime_error(path + ": obs before the first step");
			Obs o{};
			f >> o.id >> o.range >> o.bearing;
			r.steps.back().obs.push_back(o);
		}
		else
			throw std::runtime_error(path + ": unknown record " + tag);
		if (f.fail()) throw std::runtime_error(path + ": bad line: " + line);
	}
	if (!magic) throw std::runtime_error(path + ": empty");
	return r;
}
}  // namespace

int main(int argc, char** argv)
{
	using namespace mrpt::obs;
	using namespace mrpt::poses;
	if (argc != 4)
	{
		std::cerr << "usage: mrpt_kfslam INPUTS {naive|davison} ESTIMATE_OUT\n";
		return 2;
	}
	const std::string method = argv[2];
	try
	{
		const Inputs in = read_inputs(argv[1]);

		mrpt::slam::CRangeBearingKFSLAM2D slam;
		if (method == "naive") slam.KF_options.method = mrpt::bayes::kfEKFNaive;
		else if (method == "davison")
			slam.KF_options.method = mrpt::bayes::kfEKFAlaDavison;
		else
			throw std::runtime_error("method must be naive or davison");
		// The filter assumes the noise our filter assumes (the file's header).
		slam.options.std_sensor_range = static_cast<float>(in.sigma_range);
		slam.options.std_sensor_yaw = static_cast<float>(in.sigma_bearing);
		// Every observation carries its landmark ID: association by ID, no search.
		if (in.x0 != 0 || in.y0 != 0 || in.th0 != 0)
			throw std::runtime_error(
				"the filter starts at (0, 0, 0); the inputs start elsewhere");

		// Everything MRPT needs is built before the clock starts, so that only
		// processActionObservation is timed.
		std::vector<CActionCollection::Ptr> actions;
		std::vector<CSensoryFrame::Ptr> frames;
		actions.reserve(in.steps.size());
		frames.reserve(in.steps.size());
		for (const Step& s : in.steps)
		{
			// Our simulator's Euler step moves (v·dt, 0) along the heading, then turns
			// ω·dt: exactly the SE(2) increment (ds, 0, dθ). With (v, ω) noise the
			// increment's covariance in the robot frame is diag((σ_v dt)², 0,
			// (σ_ω dt)²); MRPT rotates it to the world frame itself.
			mrpt::math::CMatrixDouble33 cov;
			cov.setZero();
			cov(0, 0) = std::pow(in.sigma_v * s.dt, 2);
			cov(2, 2) = std::pow(in.sigma_omega * s.dt, 2);
			CActionRobotMovement2D mov;
			mov.poseChange =
				CPosePDFGaussian::Create(CPose2D(s.ds, 0.0, s.dtheta), cov);
			auto acts = CActionCollection::Create();
			acts->insert(mov);
			actions.push_back(acts);

			auto obs = CObservationBearingRange::Create();
			obs->minSensorDistance = static_cast<float>(in.min_range);
			obs->maxSensorDistance = static_cast<float>(in.max_range);
			obs->fieldOfView_yaw = static_cast<float>(in.fov);
			obs->sensor_std_range = static_cast<float>(in.sigma_range);
			obs->sensor_std_yaw = static_cast<float>(in.sigma_bearing);
			obs->validCovariances = false;
			for (const Obs& o : s.obs)
			{
				if (o.id < 0)
					throw std::runtime_error("a detection without an ID");
				CObservationBearingRange::TMeasurement m;
				m.range = static_cast<float>(o.range);
				m.yaw = static_cast<float>(o.bearing);
				m.pitch = 0;
				m.landmarkID = static_cast<int32_t>(o.id);
				m.covariance.setZero();
				obs->sensedData.push_back(m);
			}
			auto sf = CSensoryFrame::Create();
			sf->insert(obs);
			frames.push_back(sf);
		}

		const auto t0 = std::chrono::steady_clock::now();
		for (size_t k = 0; k < actions.size(); k++)
			slam.processActionObservation(actions[k], frames[k]);
		const double secs =
			std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
				.count();

		CPosePDFGaussian pose;
		std::vector<mrpt::math::TPoint2D> lms;
		std::map<unsigned int, mrpt::maps::CLandmark::TLandmarkID> ids;
		mrpt::math::CVectorDouble state;
		mrpt::math::CMatrixDouble cov;
		slam.getCurrentState(pose, lms, ids, state, cov);

		std::ofstream out(argv[3]);
		out.precision(17);
		out << "pose " << pose.mean.x() << ' ' << pose.mean.y() << ' '
			<< pose.mean.phi() << '\n';
		for (size_t i = 0; i < lms.size(); i++)
		{
			const auto it = ids.find(static_cast<unsigned int>(i));
			const long id = it == ids.end() ? -1 : static_cast<long>(it->second);
			out << "landmark " << id << ' ' << lms[i].x << ' ' << lms[i].y << '\n';
		}
		if (!out) throw std::runtime_error(std::string("writing ") + argv[3]);

		const size_t n = in.steps.size();
		std::printf(
			"{\"method\": \"%s\", \"steps\": %zu, \"landmarks\": %zu, "
			"\"filter_time_s\": %.6f, \"filter_us_per_step\": %.3f}\n",
			method.c_str(), n, lms.size(), secs, n ? 1e6 * secs / n : 0.0);
	}
	catch (const std::exception& e)
	{
		std::cerr << "mrpt_kfslam: " << e.what() << '\n';
		return 1;
	}
	return 0;
}
