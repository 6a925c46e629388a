//! The `rcl_interfaces` parameter services of a node whose parameters can change at run
//! time, served from the node's event loop: `~/list_parameters`, `~/get_parameters`,
//! `~/get_parameter_types`, `~/describe_parameters`, `~/set_parameters` and
//! `~/set_parameters_atomically`, as `ros2 param` and rclpy's parameter client call them.
//!
//! ros2-client's own servers describe every parameter by its value only and cannot ask the
//! node whether a change is allowed; a node using these starts with
//! [`Params::declare_runtime_on`] (ros2-client's servers off). Values live in ros2-client's
//! store: a change accepted by the node's [`ParamHandler`] is written with
//! `Node::set_parameter`, which publishes it on `/parameter_events`.

use std::pin::Pin;

use futures::{Stream, StreamExt};
use msgs::rcl_interfaces::{self as rcl, parameter_type as T};
use msgs::RosService;
use ros2_client::{Node, ParameterValue, ReadResult, RmwRequestId, Server, ServiceMapping};

use super::Params;
use crate::names::to_ros2_name;
use crate::RuntimeError;

/// What the node decides about its parameters.
pub trait ParamHandler {
    /// The descriptor of `name` (whose current value is `value`), `None` if it does not
    /// exist.
    fn describe(&self, name: &str, value: &ParameterValue) -> Option<rcl::ParameterDescriptor>;

    /// Checks the changes (all of them, together) and, if they are allowed, takes them;
    /// `Err` is the reason for refusing (nothing changed then).
    fn set(&mut self, changes: &[(String, ParameterValue)]) -> Result<(), String>;
}

impl Params {
    /// As [`Params::declare_on`], for a node that serves its parameter services itself
    /// ([`ParamServices`]): ros2-client's servers are turned off, and the values
    /// ros2-client stores are changed only through them.
    pub fn declare_runtime_on(
        &self,
        options: ros2_client::NodeOptions,
    ) -> ros2_client::NodeOptions {
        self.declare_values(options).start_parameter_services(false)
    }
}

type Req<S> = ReadResult<(RmwRequestId, <S as RosService>::Request)>;

/// One request.
pub enum ParamRequest {
    /// `~/list_parameters`.
    List(Req<rcl::ListParameters>),
    /// `~/get_parameters`.
    Get(Req<rcl::GetParameters>),
    /// `~/get_parameter_types`.
    Types(Req<rcl::GetParameterTypes>),
    /// `~/describe_parameters`.
    Describe(Req<rcl::DescribeParameters>),
    /// `~/set_parameters`.
    Set(Req<rcl::SetParameters>),
    /// `~/set_parameters_atomically`.
    SetAtomically(Req<rcl::SetParametersAtomically>),
}

type S<Srv> = Server<<Srv as RosService>::Request, <Srv as RosService>::Response>;
type RequestStream<'a> = Pin<Box<dyn Stream<Item = ParamRequest> + Send + 'a>>;

/// The six servers.
pub struct ParamServices {
    list: S<rcl::ListParameters>,
    get: S<rcl::GetParameters>,
    types: S<rcl::GetParameterTypes>,
    describe: S<rcl::DescribeParameters>,
    set: S<rcl::SetParameters>,
    set_atomically: S<rcl::SetParametersAtomically>,
}

fn server<Srv: RosService>(node: &mut Node, service: &str) -> Result<S<Srv>, RuntimeError> {
    let fqn = node.fully_qualified_name();
    let resolved = format!("{}/{service}", fqn.trim_end_matches('/'));
    let name = to_ros2_name(&resolved)?;
    let qos = crate::qos::default_qos();
    node.create_server(
        ServiceMapping::Enhanced,
        &name,
        &Srv::type_name(),
        qos.clone(),
        qos,
    )
    .map_err(|source| RuntimeError::Create {
        what: format!("the service {resolved} ({})", Srv::ros_type_name()),
        source,
    })
}

/// `ListParameters` as rclcpp answers it: the names under one of `prefixes` (all when
/// empty) at most `depth` levels (dot-separated) below it (0: any depth), and the prefixes
/// of the names listed.
pub fn list_names(names: &[String], prefixes: &[String], depth: u64) -> rcl::ListParametersResult {
    let within = |rest: &str| depth == 0 || (rest.matches('.').count() as u64) < depth;
    let mut out = rcl::ListParametersResult::default();
    for name in names {
        let listed = if prefixes.is_empty() {
            within(name)
        } else {
            prefixes
                .iter()
                .any(|p| name == p || name.strip_prefix(&format!("{p}.")).is_some_and(within))
        };
        if listed {
            out.names.push(name.clone());
            if let Some((prefix, _)) = name.rsplit_once('.') {
                if !out.prefixes.iter().any(|p| p == prefix) {
                    out.prefixes.push(prefix.to_owned());
                }
            }
        }
    }
    out
}

/// The wire value of a stored one (`NOT_SET` for none).
fn wire_value(v: Option<ParameterValue>) -> rcl::ParameterValue {
    v.map(rcl::ParameterValue::from).unwrap_or_default()
}

impl ParamServices {
    /// Creates the servers under the node's name.
    pub fn create(node: &mut Node) -> Result<ParamServices, RuntimeError> {
        Ok(ParamServices {
            list: server::<rcl::ListParameters>(node, "list_parameters")?,
            get: server::<rcl::GetParameters>(node, "get_parameters")?,
            types: server::<rcl::GetParameterTypes>(node, "get_parameter_types")?,
            describe: server::<rcl::DescribeParameters>(node, "describe_parameters")?,
            set: server::<rcl::SetParameters>(node, "set_parameters")?,
            set_atomically: server::<rcl::SetParametersAtomically>(
                node,
                "set_parameters_atomically",
            )?,
        })
    }

    /// Every request to any of them, as one stream.
    pub fn requests(&self) -> impl Stream<Item = ParamRequest> + Send + '_ {
        let streams: Vec<RequestStream<'_>> = vec![
            Box::pin(self.list.receive_request_stream().map(ParamRequest::List)),
            Box::pin(self.get.receive_request_stream().map(ParamRequest::Get)),
            Box::pin(self.types.receive_request_stream().map(ParamRequest::Types)),
            Box::pin(
                self.describe
                    .receive_request_stream()
                    .map(ParamRequest::Describe),
            ),
            Box::pin(self.set.receive_request_stream().map(ParamRequest::Set)),
            Box::pin(
                self.set_atomically
                    .receive_request_stream()
                    .map(ParamRequest::SetAtomically),
            ),
        ];
        futures::stream::select_all(streams)
    }

    /// Answers one request; a set goes through `handler` and, accepted, into `node`'s
    /// store (and onto `/parameter_events`). Returns the changes taken (empty unless a set
    /// succeeded), or the reason a response could not be sent.
    pub fn serve(
        &self,
        request: ParamRequest,
        node: &Node,
        handler: &mut impl ParamHandler,
    ) -> Result<Vec<(String, ParameterValue)>, String> {
        let mut taken = Vec::new();
        let sent = match request {
            ParamRequest::List(r) => {
                let (id, req) = r.map_err(|e| format!("list_parameters: {e:?}"))?;
                let mut names = node.list_parameters();
                names.sort();
                let result = list_names(&names, &req.prefixes, req.depth);
                self.list
                    .send_response(id, rcl::ListParametersResponse { result })
            }
            ParamRequest::Get(r) => {
                let (id, req) = r.map_err(|e| format!("get_parameters: {e:?}"))?;
                let values = req
                    .names
                    .iter()
                    .map(|n| wire_value(node.get_parameter(n)))
                    .collect();
                self.get
                    .send_response(id, rcl::GetParametersResponse { values })
            }
            ParamRequest::Types(r) => {
                let (id, req) = r.map_err(|e| format!("get_parameter_types: {e:?}"))?;
                let types = req
                    .names
                    .iter()
                    .map(|n| wire_value(node.get_parameter(n)).r#type)
                    .collect();
                self.types
                    .send_response(id, rcl::GetParameterTypesResponse { types })
            }
            ParamRequest::Describe(r) => {
                let (id, req) = r.map_err(|e| format!("describe_parameters: {e:?}"))?;
                // An unknown name gets an empty descriptor of type NOT_SET, as rclcpp's
                // (which would refuse the whole request) lets rclpy's client see.
                let descriptors = req
                    .names
                    .iter()
                    .map(|n| {
                        node.get_parameter(n)
                            .and_then(|v| handler.describe(n, &v))
                            .unwrap_or_else(|| rcl::ParameterDescriptor {
                                name: n.clone(),
                                ..Default::default()
                            })
                    })
                    .collect();
                self.describe
                    .send_response(id, rcl::DescribeParametersResponse { descriptors })
            }
            ParamRequest::Set(r) => {
                let (id, req) = r.map_err(|e| format!("set_parameters: {e:?}"))?;
                let results = req
                    .parameters
                    .into_iter()
                    .map(|p| {
                        let change = [(p.name, ParameterValue::from(p.value))];
                        let r = take(node, handler, &change);
                        if r.is_ok() {
                            taken.extend(change);
                        }
                        set_result(r)
                    })
                    .collect();
                self.set
                    .send_response(id, rcl::SetParametersResponse { results })
            }
            ParamRequest::SetAtomically(r) => {
                let (id, req) = r.map_err(|e| format!("set_parameters_atomically: {e:?}"))?;
                let changes: Vec<(String, ParameterValue)> = req
                    .parameters
                    .into_iter()
                    .map(|p| (p.name, ParameterValue::from(p.value)))
                    .collect();
                let r = take(node, handler, &changes);
                if r.is_ok() {
                    taken = changes;
                }
                self.set_atomically.send_response(
                    id,
                    rcl::SetParametersAtomicallyResponse {
                        result: set_result(r),
                    },
                )
            }
        };
        sent.map_err(|e| format!("sending a parameter service response failed: {e:?}"))?;
        Ok(taken)
    }
}

fn take(
    node: &Node,
    handler: &mut impl ParamHandler,
    changes: &[(String, ParameterValue)],
) -> Result<(), String> {
    let changes = changes
        .iter()
        .map(|(name, value)| Ok((name.clone(), typed(name, node.get_parameter(name), value)?)))
        .collect::<Result<Vec<_>, String>>()?;
    handler.set(&changes)?;
    for (name, value) in changes {
        node.set_parameter(&name, value)?;
    }
    Ok(())
}

/// `value` as the type of the parameter it changes: an integer for a floating-point
/// parameter is taken as that number (`ros2 param set NODE NAME 2` parses `2` as an
/// integer); any other change of type is refused as rclcpp refuses it.
fn typed(
    name: &str,
    current: Option<ParameterValue>,
    value: &ParameterValue,
) -> Result<ParameterValue, String> {
    let Some(current) = current else {
        return Ok(value.clone());
    };
    match (&current, value) {
        (ParameterValue::Double(_), ParameterValue::Integer(i)) => {
            Ok(ParameterValue::Double(*i as f64))
        }
        (c, v) if std::mem::discriminant(c) == std::mem::discriminant(v) => Ok(v.clone()),
        (c, v) => Err(format!(
            "Wrong parameter type, parameter {{{name}}} is of type {{{}}}, setting it to {{{}}} \
             is not allowed.",
            type_name(c),
            type_name(v)
        )),
    }
}

fn type_name(v: &ParameterValue) -> &'static str {
    match rcl::ParameterValue::from(v.clone()).r#type {
        T::BOOL => "bool",
        T::INTEGER => "integer",
        T::DOUBLE => "double",
        T::STRING => "string",
        T::BYTE_ARRAY => "byte_array",
        T::BOOL_ARRAY => "bool_array",
        T::INTEGER_ARRAY => "integer_array",
        T::DOUBLE_ARRAY => "double_array",
        T::STRING_ARRAY => "string_array",
        _ => "not set",
    }
}

fn set_result(r: Result<(), String>) -> rcl::SetParametersResult {
    rcl::SetParametersResult {
        successful: r.is_ok(),
        reason: r.err().unwrap_or_default(),
    }
}

#[cfg(test)]
mod list_tests {
    use super::{list_names, typed};
    use ros2_client::ParameterValue as P;

    #[test]
    fn a_change_keeps_the_type_but_an_integer_may_set_a_double() {
        assert_eq!(
            typed("a", Some(P::Double(1.0)), &P::Integer(2)),
            Ok(P::Double(2.0))
        );
        assert_eq!(
            typed("a", Some(P::Integer(1)), &P::Integer(2)),
            Ok(P::Integer(2))
        );
        let e = typed("a", Some(P::Integer(1)), &P::Double(2.5)).unwrap_err();
        assert!(
            e.contains("is of type {integer}, setting it to {double}"),
            "{e}"
        );
        assert!(typed("a", Some(P::String("x".into())), &P::Boolean(true)).is_err());
    }

    #[test]
    fn lists_as_rclcpp_by_prefix_and_depth() {
        let names: Vec<String> = ["a", "b.c", "b.d.e"].map(String::from).to_vec();
        let all = list_names(&names, &[], 0);
        assert_eq!(all.names, names);
        assert_eq!(all.prefixes, ["b", "b.d"]);
        assert_eq!(list_names(&names, &[], 1).names, ["a"]);
        assert_eq!(list_names(&names, &["b".into()], 1).names, ["b.c"]);
        assert_eq!(list_names(&names, &["b".into()], 0).names, ["b.c", "b.d.e"]);
    }
}
